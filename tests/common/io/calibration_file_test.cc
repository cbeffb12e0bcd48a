// Tests of calibration files: OpenCV reads ours unchanged, we read OpenCV's own sample output, exact round trips,
// and one-line errors naming file and node.
#include "common/io/calibration_file.h"

#include <gtest/gtest.h>

#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using testing::ErrorOf;

uint64_t Bits(double v) { return std::bit_cast<uint64_t>(v); }

// What the writer stores for v: v itself, except −0 → +0 (OpenCV's formatter drops the sign of zero, so the
// writer stores +0 deliberately rather than by accident).
uint64_t WrittenBits(double v) { return Bits(v == 0.0 ? 0.0 : v); }

// A double with a random mantissa and a random exponent: no short decimal form, so a lossy writer shows.
double Awkward(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng) * (1.0 + std::ldexp(1.0, -40));
}

MultiCameraCalibration RandomCalibration(std::mt19937_64& rng) {
  MultiCameraCalibration c;
  for (int i = 0; i < 3; ++i) {
    CalibratedCamera cam;
    cam.id = "cam" + std::to_string(i);
    cam.role = i == 2 ? CameraRole::kPrincipal : CameraRole::kWitness;
    const bool fisheye = i == 1;
    const bool rational = i == 0;
    cam.intrinsics.model = fisheye    ? CameraModel(KannalaBrandt{})
                           : rational ? CameraModel(PinholeRational{})
                                      : CameraModel(PinholeBrownConrady{});
    cam.intrinsics.width = 1920;
    cam.intrinsics.height = 1080;
    cam.intrinsics.params = {Awkward(rng, 800, 2000), Awkward(rng, 800, 2000), Awkward(rng, 900, 1000),
                             Awkward(rng, 500, 600)};
    for (int k = 0; k < CameraModelNumParams(cam.intrinsics.model) - 4; ++k)
      cam.intrinsics.params.push_back(Awkward(rng, -0.3, 0.3) * 1e-3);
    cam.intrinsics.params[5] = -0.0;  // stored as +0 (see WrittenBits)
    const Eigen::Vector3d axis = Eigen::Vector3d(Awkward(rng, -1, 1), Awkward(rng, -1, 1), 1).normalized();
    cam.T_world_cam = Rigid3d::FromAngleAxisTranslation(
        Awkward(rng, -3, 3) * axis, Eigen::Vector3d(Awkward(rng, -5, 5), Awkward(rng, -5, 5), Awkward(rng, 0, 3)));
    for (std::size_t k = 0; k < cam.intrinsics.params.size(); ++k) cam.intrinsics_sigma.push_back(Awkward(rng, 0, 1));
    Eigen::Matrix<double, 6, 1> pose_sigma;
    for (int k = 0; k < 6; ++k) pose_sigma(k) = Awkward(rng, 1e-6, 1e-2);
    cam.pose_sigma = pose_sigma;
    cam.rms_px = Awkward(rng, 0.1, 0.5);
    cam.num_observations = 1000 + i;
    c.cameras.push_back(cam);
  }
  c.cameras[2].intrinsics_sigma.clear();  // optional nodes may be absent
  c.cameras[2].pose_sigma.reset();
  c.cameras[2].rms_px.reset();
  c.cameras[2].num_observations.reset();
  return c;
}

// Writes `text` (an OpenCV FileStorage file) to the scratch folder.
std::filesystem::path WriteText(const std::string& name, const std::string& text) {
  const std::filesystem::path path = testing::ScratchDir() / name;
  WriteTextFileAtomically(path, text);
  return path;
}

// A valid one-camera multi-camera file as text, written with plain OpenCV; `extra` adds nodes to the camera map,
// `k` and `d` replace the camera matrix and distortion.
std::string OneCameraText(const std::function<void(cv::FileStorage&)>& extra = {}, cv::Mat k = {}, cv::Mat d = {},
                          bool with_pose = true) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  fs << "format"
     << "lightcap.calibration/1"
     << "num_cameras" << 1 << "cameras"
     << "["
     << "{";
  fs << "id"
     << "w0"
     << "role"
     << "witness"
     << "model"
     << "pinhole_brown_conrady";
  fs << "image_width" << 640 << "image_height" << 480;
  fs << "camera_matrix" << (k.empty() ? cv::Mat(cv::Matx33d(500, 0, 320, 0, 500, 240, 0, 0, 1)) : k);
  fs << "distortion_coefficients" << (d.empty() ? cv::Mat(cv::Matx<double, 1, 5>(0.1, -0.01, 0, 0, 0.001)) : d);
  if (with_pose) fs << "T_world_cam" << cv::Mat(cv::Matx44d::eye());
  if (extra) extra(fs);
  fs << "}"
     << "]";
  return fs.releaseAndGetString();
}

TEST(CalibrationFileTest, PlainOpenCvReadsOurFileBitIdentically) {
  SCOPED_TRACE("seed " + std::to_string(testing::TestSeed()) + " (rerun with LIGHTCAP_TEST_SEED)");
  std::mt19937_64 rng = testing::TestRng();
  const MultiCameraCalibration calibration = RandomCalibration(rng);
  const std::filesystem::path path = testing::ScratchDir() / "calibration.yaml";
  WriteCalibrationFile(calibration, path);

  // Only OpenCV from here on.
  cv::FileStorage fs(path.string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<std::string>(fs["format"]), "lightcap.calibration/1");
  EXPECT_EQ(static_cast<int>(fs["num_cameras"]), 3);
  cv::FileNode cameras = fs["cameras"];
  ASSERT_EQ(cameras.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const CalibratedCamera& want = calibration.cameras[static_cast<std::size_t>(i)];
    const std::vector<double>& p = want.intrinsics.params;
    cv::Mat k, d, t;
    cameras[i]["camera_matrix"] >> k;
    cameras[i]["distortion_coefficients"] >> d;
    cameras[i]["T_world_cam"] >> t;
    EXPECT_EQ(static_cast<std::string>(cameras[i]["id"]), want.id);
    EXPECT_EQ(static_cast<int>(cameras[i]["image_width"]), 1920);
    ASSERT_EQ(k.type(), CV_64F);
    ASSERT_EQ(k.size(), cv::Size(3, 3));
    EXPECT_EQ(Bits(k.at<double>(0, 0)), WrittenBits(p[0]));
    EXPECT_EQ(Bits(k.at<double>(1, 1)), WrittenBits(p[1]));
    EXPECT_EQ(Bits(k.at<double>(0, 2)), WrittenBits(p[2]));
    EXPECT_EQ(Bits(k.at<double>(1, 2)), WrittenBits(p[3]));
    EXPECT_EQ(k.at<double>(0, 1), 0.0);
    EXPECT_EQ(k.at<double>(2, 2), 1.0);
    ASSERT_EQ(d.type(), CV_64F);
    ASSERT_EQ(d.size(), cv::Size(static_cast<int>(p.size()) - 4, 1)) << "1 x N, OpenCV order";
    for (int j = 0; j < d.cols; ++j)
      EXPECT_EQ(Bits(d.at<double>(0, j)), WrittenBits(p[static_cast<std::size_t>(4 + j)])) << j;
    ASSERT_EQ(t.size(), cv::Size(4, 4));
    const Eigen::Matrix4d want_t = want.T_world_cam.ToMatrix4();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) EXPECT_EQ(Bits(t.at<double>(r, c)), WrittenBits(want_t(r, c)));
    }
  }
}

TEST(CalibrationFileTest, OurRoundTripPreservesEveryDouble) {
  SCOPED_TRACE("seed " + std::to_string(testing::TestSeed()) + " (rerun with LIGHTCAP_TEST_SEED)");
  std::mt19937_64 rng = testing::TestRng();
  const MultiCameraCalibration calibration = RandomCalibration(rng);
  const std::filesystem::path path = testing::ScratchDir() / "calibration.yaml";
  WriteCalibrationFile(calibration, path);
  const MultiCameraCalibration back = ReadCalibrationFile(path);
  ASSERT_EQ(back.cameras.size(), calibration.cameras.size());
  for (std::size_t i = 0; i < back.cameras.size(); ++i) {
    const CalibratedCamera& a = calibration.cameras[i];
    const CalibratedCamera& b = back.cameras[i];
    EXPECT_EQ(b.id, a.id);
    EXPECT_EQ(b.role, a.role);
    EXPECT_EQ(CameraModelName(b.intrinsics.model), CameraModelName(a.intrinsics.model));
    EXPECT_EQ(b.intrinsics.width, a.intrinsics.width);
    EXPECT_EQ(b.intrinsics.height, a.intrinsics.height);
    ASSERT_EQ(b.intrinsics.params.size(), a.intrinsics.params.size());
    for (std::size_t k = 0; k < a.intrinsics.params.size(); ++k) {
      EXPECT_EQ(Bits(b.intrinsics.params[k]), WrittenBits(a.intrinsics.params[k])) << a.id << " param " << k;
    }
    // The file holds the rotation as a matrix, memory as a unit quaternion: matrix → quaternion → matrix
    // rounds each entry by a few ε (16ε bounds it); the translation is copied, so it comes back bit-exact.
    const Eigen::Matrix3d ra = a.T_world_cam.rotation.toRotationMatrix();
    const Eigen::Matrix3d rb = b.T_world_cam.rotation.toRotationMatrix();
    EXPECT_LE((ra - rb).cwiseAbs().maxCoeff(), 16 * std::numeric_limits<double>::epsilon()) << a.id;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(Bits(b.T_world_cam.translation(k)), WrittenBits(a.T_world_cam.translation(k))) << a.id;
    }
    EXPECT_EQ(b.intrinsics_sigma, a.intrinsics_sigma);
    EXPECT_EQ(b.pose_sigma.has_value(), a.pose_sigma.has_value());
    if (a.pose_sigma) {
      EXPECT_EQ(*b.pose_sigma, *a.pose_sigma);
    }
    EXPECT_EQ(b.rms_px, a.rms_px);
    EXPECT_EQ(b.num_observations, a.num_observations);
  }
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
}

// The optional joint covariance: a random symmetric positive semi-definite matrix over the three cameras' blocks
// (6 + 12, 6 + 8, 6 + 9) comes back bit-identical; the wrong size, an asymmetric matrix or a negative variance is an
// error naming the node.
TEST(CalibrationFileTest, JointCovarianceRoundTripsAndIsChecked) {
  std::mt19937_64 rng = testing::TestRng();
  MultiCameraCalibration calibration = RandomCalibration(rng);
  const int n = calibration.JointCovarianceOffset(calibration.cameras.size());
  EXPECT_EQ(n, 18 + 14 + 15);
  EXPECT_EQ(calibration.JointCovarianceOffset(1), 18);
  Eigen::MatrixXd a(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = Awkward(rng, -1, 1) * 1e-4;
  calibration.joint_covariance = a * a.transpose();
  const std::filesystem::path path = testing::ScratchDir() / "calibration_joint.yaml";
  WriteCalibrationFile(calibration, path);
  const MultiCameraCalibration back = ReadCalibrationFile(path);
  ASSERT_TRUE(back.joint_covariance.has_value());
  ASSERT_EQ(back.joint_covariance->rows(), n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      ASSERT_EQ(Bits((*back.joint_covariance)(i, j)), WrittenBits((*calibration.joint_covariance)(i, j)));

  MultiCameraCalibration bad = calibration;
  bad.joint_covariance = Eigen::MatrixXd::Identity(n - 1, n - 1);
  EXPECT_NE(ErrorOf([&] { WriteCalibrationFile(bad, path); }).find("joint_covariance: expected a 47x47 matrix"),
            std::string::npos);
  bad.joint_covariance = Eigen::MatrixXd::Identity(n, n);
  (*bad.joint_covariance)(0, 1) = 0.5;
  EXPECT_NE(ErrorOf([&] { WriteCalibrationFile(bad, path); }).find("joint_covariance: not symmetric"),
            std::string::npos);
  bad.joint_covariance = -Eigen::MatrixXd::Identity(n, n);
  EXPECT_NE(ErrorOf([&] { WriteCalibrationFile(bad, path); }).find("joint_covariance: negative variance"),
            std::string::npos);
}

// OpenCV's own calibration output (samples/data/left_intrinsics.yml); reference values from its SOURCE.txt.
TEST(CalibrationFileTest, ReadsOpenCvSampleOutput) {
  LIGHTCAP_REQUIRE_DATA(path, "opencv_chessboard_640x480/left_intrinsics.yml");
  const OpenCvCameraCalibration c = ReadOpenCvCalibrationFile(path);
  const std::vector<double>& p = c.intrinsics.params;
  EXPECT_EQ(CameraModelName(c.intrinsics.model), "pinhole_brown_conrady");
  EXPECT_EQ(c.intrinsics.width, 640);
  EXPECT_EQ(c.intrinsics.height, 480);
  ASSERT_EQ(p.size(), 9u);
  // SOURCE.txt prints 4 decimals for K and 5 for D: agreement to half a unit of the last printed digit.
  EXPECT_NEAR(p[0], 535.9157, 5e-5);
  EXPECT_NEAR(p[1], 535.9157, 5e-5);
  EXPECT_NEAR(p[2], 342.2832, 5e-5);
  EXPECT_NEAR(p[3], 235.5708, 5e-5);
  const double d[] = {-0.26637, -0.03859, 0.00178, -0.00028, 0.23839};
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(p[static_cast<std::size_t>(4 + k)], d[k], 5e-6) << k;
  // And exactly the file's own digits.
  EXPECT_EQ(p[0], 5.3591573396163199e+02);
  EXPECT_EQ(p[8], 2.3839153080878486e-01);
  ASSERT_TRUE(c.avg_reprojection_error_px.has_value());
  EXPECT_NEAR(*c.avg_reprojection_error_px, 0.3926, 5e-5);
  EXPECT_EQ(c.nframes, 13);
  EXPECT_EQ(c.board_width, 9);
  EXPECT_EQ(c.board_height, 6);
  EXPECT_EQ(c.flags, 2);
  EXPECT_EQ(ReadCameraIntrinsics(path).params, p);
}

TEST(CalibrationFileTest, SingleCameraFileInOpenCvSampleLayout) {
  OpenCvCameraCalibration c;
  c.intrinsics = {PinholeBrownConrady{}, 640, 480, {535.9, 535.8, 342.3, 235.6, -0.27, -0.04, 0.002, -0.0003, 0.24}};
  c.avg_reprojection_error_px = 0.39;
  c.nframes = 13;
  c.board_width = 9;
  c.board_height = 6;
  c.square_size = 0.025;
  const std::filesystem::path path = testing::ScratchDir() / "camera.yml";
  WriteOpenCvCalibrationFile(c, path);
  // Read like samples/cpp/calibration.cpp's users do.
  cv::FileStorage fs(path.string(), cv::FileStorage::READ);
  cv::Mat k, d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  EXPECT_EQ(static_cast<int>(fs["image_width"]), 640);
  EXPECT_EQ(static_cast<int>(fs["image_height"]), 480);
  EXPECT_EQ(static_cast<double>(fs["avg_reprojection_error"]), 0.39);
  EXPECT_EQ(static_cast<int>(fs["fisheye_model"]), 0);
  EXPECT_FALSE(static_cast<std::string>(fs["calibration_time"]).empty());
  EXPECT_EQ(k.at<double>(0, 0), 535.9);
  EXPECT_EQ(k.at<double>(1, 2), 235.6);
  EXPECT_EQ(d.size(), cv::Size(1, 5));  // 5 x 1 like the sample
  EXPECT_EQ(d.at<double>(4), 0.24);
  const OpenCvCameraCalibration back = ReadOpenCvCalibrationFile(path);
  EXPECT_EQ(back.intrinsics.params, c.intrinsics.params);
  EXPECT_EQ(back.square_size, 0.025);

  c.intrinsics = {KannalaBrandt{}, 6000, 4000, {1273.2, 1273.1, 3000.5, 2000.5, 0.02, -0.004, 0.001, -0.0002}};
  WriteOpenCvCalibrationFile(c, path);
  const CameraIntrinsics fisheye = ReadCameraIntrinsics(path);
  EXPECT_EQ(CameraModelName(fisheye.model), "kannala_brandt");
  EXPECT_EQ(fisheye.params, c.intrinsics.params);
}

TEST(CalibrationFileTest, ReadCameraIntrinsicsPicksTheCameraById) {
  SCOPED_TRACE("seed " + std::to_string(testing::TestSeed()) + " (rerun with LIGHTCAP_TEST_SEED)");
  std::mt19937_64 rng = testing::TestRng();
  const MultiCameraCalibration calibration = RandomCalibration(rng);
  const std::filesystem::path path = testing::ScratchDir() / "calibration.yaml";
  WriteCalibrationFile(calibration, path);
  EXPECT_EQ(ReadCameraIntrinsics(path, "cam1").params, calibration.cameras[1].intrinsics.params);
  EXPECT_EQ(ErrorOf([&] { ReadCameraIntrinsics(path, "cam9"); }),
            path.string() + ": cameras: no camera 'cam9' (ids: cam0, cam1, cam2)");
  EXPECT_EQ(ErrorOf([&] { ReadCameraIntrinsics(path); }),
            path.string() + ": cameras: the file holds 3 cameras; name one (ids: cam0, cam1, cam2)");
  EXPECT_EQ(calibration.FindCamera("cam2")->role, CameraRole::kPrincipal);
}

TEST(CalibrationFileTest, AcceptsOpenCvDistortionVariants) {
  // N x 1, 4 coefficients (k3 = 0), and 8 coefficients whose rational terms are zero.
  const std::filesystem::path a =
      WriteText("a.yaml", OneCameraText({}, {}, cv::Mat(cv::Matx<double, 5, 1>(0.1, 0.2, 0.3, 0.4, 0.5))));
  EXPECT_EQ(ReadCalibrationFile(a).cameras[0].intrinsics.params[8], 0.5);
  const std::filesystem::path b =
      WriteText("b.yaml", OneCameraText({}, {}, cv::Mat(cv::Matx<double, 1, 4>(0.1, 0.2, 0.3, 0.4))));
  EXPECT_EQ(ReadCalibrationFile(b).cameras[0].intrinsics.params[8], 0.0);
  const std::filesystem::path c =
      WriteText("c.yaml", OneCameraText({}, {}, cv::Mat(cv::Matx<double, 1, 8>(0.1, 0.2, 0.3, 0.4, 0.5, 0, 0, 0))));
  EXPECT_EQ(ReadCalibrationFile(c).cameras[0].intrinsics.params.size(), 9u);
}

// The rational model (OpenCV's CALIB_RATIONAL_MODEL) in both layouts: OpenCV reads K and the 8 coefficients
// and its projectPoints lands where lightcap's Project does (1e-9 px: formula, not rounding, see
// tests/common/camera); lightcap reads OpenCV's 8-coefficient sample layout as the rational model.
TEST(CalibrationFileTest, RationalModelIsWhatOpenCvReads) {
  const std::vector<double> params = {1141.59, 1133.57, 946.36, 542.72, 3.7306, 1.3271,
                                      1.26e-4, 1.14e-4, 0.028137, 4.1334, 2.7204, 0.27505};
  MultiCameraCalibration calibration;
  CalibratedCamera cam;
  cam.id = "wide";
  cam.intrinsics = {PinholeRational{}, 1920, 1080, params};
  calibration.cameras.push_back(cam);
  const std::filesystem::path path = testing::ScratchDir() / "rational.yaml";
  WriteCalibrationFile(calibration, path);
  const MultiCameraCalibration back = ReadCalibrationFile(path);
  EXPECT_EQ(CameraModelName(back.cameras[0].intrinsics.model), "pinhole_rational");
  EXPECT_EQ(back.cameras[0].intrinsics.params, params);

  cv::FileStorage fs(path.string(), cv::FileStorage::READ);
  cv::Mat k, d;
  fs["cameras"][0]["camera_matrix"] >> k;
  fs["cameras"][0]["distortion_coefficients"] >> d;
  EXPECT_EQ(static_cast<std::string>(fs["cameras"][0]["model"]), "pinhole_rational");
  ASSERT_EQ(d.size(), cv::Size(8, 1));
  const std::vector<cv::Point3d> points = {{0.3, -0.2, 1.0}, {-0.8, 0.45, 1.0}, {0.0, 0.0, 2.0}, {0.9, 0.5, 1.0}};
  std::vector<cv::Point2d> cv_uv;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, d, cv_uv);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::optional<Eigen::Vector2d> uv =
        Project(back.cameras[0].intrinsics, Eigen::Vector3d(points[i].x, points[i].y, points[i].z));
    ASSERT_TRUE(uv.has_value());
    EXPECT_LE((*uv - Eigen::Vector2d(cv_uv[i].x, cv_uv[i].y)).norm(), 1e-9) << i;
  }

  // The single-camera layout: written with CALIB_RATIONAL_MODEL's flag as the caller sets it, 8 × 1 as OpenCV's
  // sample writes it, and read back as the rational model (the layout names no model: k4..k6 ≠ 0 say it).
  OpenCvCameraCalibration single;
  single.intrinsics = cam.intrinsics;
  single.flags = cv::CALIB_RATIONAL_MODEL;
  const std::filesystem::path one = testing::ScratchDir() / "rational_single.yml";
  WriteOpenCvCalibrationFile(single, one);
  cv::FileStorage fs1(one.string(), cv::FileStorage::READ);
  fs1["distortion_coefficients"] >> d;
  EXPECT_EQ(d.size(), cv::Size(1, 8));
  EXPECT_EQ(static_cast<int>(fs1["flags"]), cv::CALIB_RATIONAL_MODEL);
  const CameraIntrinsics read = ReadCameraIntrinsics(one);
  EXPECT_EQ(CameraModelName(read.model), "pinhole_rational");
  EXPECT_EQ(read.params, params);
  // 14 coefficients (OpenCV's full vector) with zero thin-prism and tilt terms are the rational model too.
  cv::Mat d14 = cv::Mat::zeros(14, 1, CV_64F);
  for (int i = 0; i < 8; ++i) d14.at<double>(i) = params[static_cast<std::size_t>(4 + i)];
  {
    cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
    out << "image_width" << 1920 << "image_height" << 1080 << "camera_matrix" << k << "distortion_coefficients"
        << d14;
    const std::filesystem::path p14 = WriteText("rational14.yml", out.releaseAndGetString());
    EXPECT_EQ(ReadCameraIntrinsics(p14).params, params);
  }
  d14.at<double>(9) = 1e-3;  // s2: a thin-prism term
  cv::FileStorage out(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  out << "image_width" << 1920 << "image_height" << 1080 << "camera_matrix" << k << "distortion_coefficients" << d14;
  const std::filesystem::path prism = WriteText("prism.yml", out.releaseAndGetString());
  EXPECT_EQ(ErrorOf([&] { ReadCameraIntrinsics(prism); }),
            prism.string() + ": distortion_coefficients: coefficient 9 = 0.001 is not zero: OpenCV's thin-prism and "
                             "tilt terms are not supported (pinhole_rational has k1 k2 p1 p2 k3 k4 k5 k6)");
}

TEST(CalibrationFileTest, ErrorsNameFileAndNode) {
  const auto error_of_text = [](const std::string& name, const std::string& text) {
    const std::filesystem::path path = WriteText(name, text);
    return ErrorOf([&] { ReadCalibrationFile(path); }).substr(path.parent_path().string().size() + 1);
  };
  EXPECT_EQ(error_of_text("k.yaml", OneCameraText({}, cv::Mat(cv::Matx31d(500, 500, 1)))),
            "k.yaml: cameras[0].camera_matrix: expected a 3x3 matrix, got 3x1");
  EXPECT_EQ(error_of_text("skew.yaml", OneCameraText({}, cv::Mat(cv::Matx33d(500, 2, 320, 0, 500, 240, 0, 0, 1)))),
            "skew.yaml: cameras[0].camera_matrix: skew K[0][1] = 2 is not supported (lightcap models have none)");
  EXPECT_EQ(error_of_text("nan.yaml", OneCameraText({}, cv::Mat(cv::Matx33d(NAN, 0, 320, 0, 500, 240, 0, 0, 1)))),
            "nan.yaml: cameras[0].camera_matrix: has non-finite values");
  EXPECT_EQ(error_of_text("fx.yaml", OneCameraText({}, cv::Mat(cv::Matx33d(-5, 0, 320, 0, 500, 240, 0, 0, 1)))),
            "fx.yaml: cameras[0].camera_matrix: fx and fy must be > 0 px, got -5 and 500");
  EXPECT_EQ(error_of_text("d.yaml", OneCameraText({}, {}, cv::Mat(cv::Matx<double, 1, 3>(0.1, 0.2, 0.3)))),
            "d.yaml: cameras[0].distortion_coefficients: expected 5 coefficients (k1 k2 p1 p2 k3) for "
            "pinhole_brown_conrady, got 3");
  EXPECT_EQ(error_of_text("r.yaml",
                          OneCameraText({}, {}, cv::Mat(cv::Matx<double, 1, 8>(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0, 0)))),
            "r.yaml: cameras[0].distortion_coefficients: coefficient 5 = 0.6 is not zero: OpenCV's rational terms "
            "need model pinhole_rational (pinhole_brown_conrady has k1 k2 p1 p2 k3)");
  EXPECT_EQ(error_of_text("u.yaml", OneCameraText([](cv::FileStorage& fs) { fs << "rms_pix" << 0.3; })),
            "u.yaml: cameras[0].rms_pix: unknown node 'rms_pix' (did you mean 'rms_px'? known: id, role, model, "
            "image_width, image_height, camera_matrix, distortion_coefficients, T_world_cam, intrinsics_sigma, "
            "pose_sigma, rms_px, num_observations)");
  EXPECT_EQ(error_of_text("ps.yaml", OneCameraText([](cv::FileStorage& fs) {
                            fs << "pose_sigma" << cv::Mat(cv::Matx13d(1, 2, 3));
                          })),
            "ps.yaml: cameras[0].pose_sigma: expected 6 values (rx ry rz rad, tx ty tz m), got 3");
  EXPECT_EQ(error_of_text("w.yaml", OneCameraText([](cv::FileStorage& fs) {
                            fs << "num_observations"
                               << "many";
                          })),
            "w.yaml: cameras[0].num_observations: expected an integer");
  std::string text = OneCameraText();
  EXPECT_EQ(error_of_text("n.yaml", text.replace(text.find("num_cameras: 1"), 14, "num_cameras: 2")),
            "n.yaml: num_cameras: says 2 but cameras holds 1");
  text = OneCameraText();
  EXPECT_EQ(error_of_text("f.yaml", text.replace(text.find("calibration/1"), 13, "calibration/9")),
            "f.yaml: format: expected 'lightcap.calibration/1', got 'lightcap.calibration/9'");
  EXPECT_EQ(error_of_text("m.yaml", OneCameraText({}, {}, {}, /*with_pose=*/false)),
            "m.yaml: cameras[0].T_world_cam: missing required node");
  EXPECT_EQ(error_of_text("plain.yaml", "format: lightcap.calibration/1\n")
                .rfind("plain.yaml: not an OpenCV FileStorage file (YAML must begin with '%YAML:1.0'", 0),
            0u);
  EXPECT_EQ(ErrorOf([] { ReadCalibrationFile("/nonexistent/calibration.yaml"); }),
            "/nonexistent/calibration.yaml: cannot open file: No such file or directory");
  const std::filesystem::path other = WriteText("other.yaml", "%YAML:1.0\n---\nsomething: 1\n");
  EXPECT_EQ(ErrorOf([&] { ReadCameraIntrinsics(other); }),
            other.string() +
                ": neither a lightcap calibration file (no 'format' node) nor an OpenCV camera file "
                "(no 'camera_matrix' node)");
}

TEST(CalibrationFileTest, SyntaxErrorCarriesItsLine) {
  const std::filesystem::path path =
      WriteText("syntax.yaml", "%YAML:1.0\n---\nformat: \"lightcap.calibration/1\"\ncameras: [1, 2\nx: 3\n");
  const std::string message = ErrorOf([&] { ReadCalibrationFile(path); });
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.rfind(path.string() + ":5: FileStorage syntax error: ", 0), 0u) << message;
}

// OpenCV 4.6's YAMLParser::parse never returns on text after the top-level map whose byte 3 further on is a lone
// '-' (found by fuzzing, docs/fuzzing.md): such text is refused before OpenCV sees it, with its line. If the
// check missed one of these, this test would hang (ctest's timeout), not pass.
TEST(CalibrationFileTest, YamlTextAfterTheTopLevelMapIsRefusedBeforeOpenCv) {
  const struct {
    const char* name;
    std::string text;
    std::string expect;
  } refused[] = {
      {"dedent.yaml", "%YAML:1.0\n      image_width: 1919\n   at=-\n", ":3: malformed FileStorage YAML: a line "
       "starting left of the top-level map's first key (column 7) ends the map"},
      {"after-end.yaml", "%YAML:1.0\n---\nimage_width: 1\n...-\n", ":4: malformed FileStorage YAML: a line"},
      {"second.yaml", "%YAML:1.0\n  image_width: 1\n---\n  -x\n",
       ":4: malformed FileStorage YAML: text after the end of the top-level map"},
      {"nul.yaml", std::string("%YAML:1.0\nimage_width: \0\x0f,1\n", 28), ":2: malformed FileStorage YAML: a NUL byte"},
      {"sequence.yaml", "%YAML:1.0\n---\n- 1\n-2\n", ":3: malformed FileStorage YAML: the top level is a sequence"},
      {"high-byte-key.yaml", "%YAML:1.0\n---\xe1image_width: 0\n...-\n", ":3: malformed FileStorage YAML: a line"},
      {"xml-after-marker.yaml", "%YAML:1.0\n---\n<?xml a: 1\n...-\n", ":4: malformed FileStorage YAML: a line"},
      {"empty-document.yaml", "%YAML:1.0\n---\n# a comment\n...-\n", ":4: malformed FileStorage YAML: the document ends"},
      {"flow.yaml", "%YAML:1.0\n---\n{ a: 1 }\n", ":3: malformed FileStorage YAML: the top level is a flow collection"},
      {"tab.yaml", "%YAML:1.0\nimage_width: 1\n\t-\n", ":3: malformed FileStorage YAML: a tab in the indentation"},
  };
  for (const auto& c : refused) {
    const std::filesystem::path path = WriteText(c.name, c.text);
    const std::string message = ErrorOf([&] { ReadCalibrationFile(path); });
    EXPECT_EQ(message.rfind(path.string() + c.expect, 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  // What may stand after the map: a `...` line, comments and blank lines (CRLF too); an indented map. (A `---` in
  // the map's own column is a key to OpenCV, which refuses it: "Key may not start with '-'".)
  const std::string text = OneCameraText();
  for (const std::string& tail : {std::string("...\n"), std::string("...\n# end\n\n"), std::string("... # x\r\n")}) {
    const std::filesystem::path path = WriteText("tail.yaml", text + tail);
    EXPECT_EQ(ReadCalibrationFile(path).cameras.size(), 1u) << tail;
  }
  std::string indented = "%YAML:1.0\n";
  for (std::size_t b = text.find('\n', text.find("---")) + 1, e; b < text.size(); b = e + 1) {
    e = text.find('\n', b);
    indented += "  " + text.substr(b, e - b) + "\n";
  }
  EXPECT_EQ(ReadCalibrationFile(WriteText("indented.yaml", indented)).cameras.size(), 1u) << indented;
}

TEST(CalibrationFileTest, WriterRefusesInvalidCalibrations) {
  SCOPED_TRACE("seed " + std::to_string(testing::TestSeed()) + " (rerun with LIGHTCAP_TEST_SEED)");
  std::mt19937_64 rng = testing::TestRng();
  MultiCameraCalibration calibration = RandomCalibration(rng);
  calibration.cameras[1].id = "cam0";
  const std::filesystem::path path = testing::ScratchDir() / "calibration.yaml";
  EXPECT_EQ(ErrorOf([&] { WriteCalibrationFile(calibration, path); }),
            path.string() + ": cameras[1].id: duplicate camera id 'cam0' (also cameras[0]) (not written)");
  calibration = RandomCalibration(rng);
  calibration.cameras[0].intrinsics.params.pop_back();
  EXPECT_EQ(
      ErrorOf([&] { WriteCalibrationFile(calibration, path); }),
      path.string() +
          ": cameras[0].params: expected 12 parameters (fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6), got 11 (not written)");
  calibration = RandomCalibration(rng);
  calibration.cameras[0].T_world_cam.rotation.coeffs() *= 2.0;  // breaks the unit-quaternion invariant
  EXPECT_EQ(ErrorOf([&] {
              WriteCalibrationFile(calibration, path);
            }).rfind(path.string() + ": cameras[0].T_world_cam: the rotation quaternion is not unit", 0),
            0u);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace lightcap
