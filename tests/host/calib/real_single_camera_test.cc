// Real single-camera calibrations against OpenCV's references: the chessboard left01–14 and the ROS fisheye set.
//
// A reference calibration is a function of its corners as much as of its solver, so each set is checked twice:
//  * with the corners the reference was computed from (OpenCV's sample pipeline; ROS's camera_calibration
//    pipeline, emulated below): our calibration must then land on the reference intrinsics;
//  * with lightcap's own detector (the default): the RMS bar holds, and the intrinsics must agree with OpenCV's
//    own solver run on the same corners (same objective, so only the optimiser differs).
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#include "host/calib/calibrator.h"
#include "host/calib/image_observations.h"
#include "tests/testing/test_support.h"

namespace lightcap::calib {
namespace {

const char* const kLeft[] = {"left01", "left02", "left03", "left04", "left05", "left06", "left07",
                             "left08", "left09", "left11", "left12", "left13", "left14"};

std::vector<std::filesystem::path> LeftImages(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> images;
  for (const char* n : kLeft) images.push_back(dir / (std::string(n) + ".jpg"));
  return images;
}

std::vector<std::filesystem::path> FisheyeImages(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> images;
  for (int i = 0; i < 24; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "left-%04d.png", i);
    images.push_back(dir / name);
  }
  return images;
}

void PrintResult(const char* what, const CalibrationResult& r) {
  const auto& K = r.estimate.intrinsics[0];
  std::printf("%s: K %.4f %.4f %.4f %.4f, RMS %.4f px, %zu rejected, start %s %.1f px\n", what, K[0], K[1], K[2], K[3],
              r.summary.rms_px, r.summary.rejected.size(), r.init[0].focal_source.c_str(), r.init[0].initial_focal_px);
}

// OpenCV's calibrateCamera (pinhole, 5 coefficients) on the observations of `data`: the solver baseline.
cv::Matx33d OpenCvPinhole(const CalibrationData& data, double* rms) {
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (const PatternObservation& o : data.observations) {
    object.emplace_back();
    image.emplace_back();
    for (std::size_t i = 0; i < o.point_ids.size(); ++i) {
      const Eigen::Vector3d& p = data.object_points[o.point_ids[i]];
      object.back().emplace_back(p.x(), p.y(), p.z());
      image.back().emplace_back(o.image_points[i].x(), o.image_points[i].y());
    }
  }
  cv::Mat K, D;
  std::vector<cv::Mat> r, t;
  *rms = cv::calibrateCamera(object, image, cv::Size(data.cameras[0].width, data.cameras[0].height), K, D, r, t, 0,
                             cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-14));
  return cv::Matx33d(K);
}

// OpenCV's fisheye calibration with the flags the ROS reference used (it diverges without them).
cv::Matx33d OpenCvFisheye(const CalibrationData& data, double* rms) {
  std::vector<std::vector<cv::Point3d>> object;
  std::vector<std::vector<cv::Point2d>> image;
  for (const PatternObservation& o : data.observations) {
    object.emplace_back();
    image.emplace_back();
    for (std::size_t i = 0; i < o.point_ids.size(); ++i) {
      const Eigen::Vector3d& p = data.object_points[o.point_ids[i]];
      object.back().emplace_back(p.x(), p.y(), p.z());
      image.back().emplace_back(o.image_points[i].x(), o.image_points[i].y());
    }
  }
  cv::Matx33d K;
  cv::Vec4d D;
  std::vector<cv::Vec3d> r, t;
  *rms = cv::fisheye::calibrate(
      object, image, cv::Size(data.cameras[0].width, data.cameras[0].height), K, D, r, t,
      cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_CHECK_COND | cv::fisheye::CALIB_FIX_SKEW,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-14));
  return K;
}

// ROS camera_calibration's corners (calibrator.py, mono): detection on the image scaled to ~VGA, cornerSubPix there
// with half of the smallest corner distance as radius, then at full resolution with radius ceil(scale).
CalibrationData RosFisheyeCorners(const std::vector<std::filesystem::path>& images, const CalibrationPattern& pattern) {
  CalibrationData data;
  data.object_points = pattern.ObjectPoints();
  const cv::Size size = pattern.PatternSize();
  for (const std::filesystem::path& path : images) {
    const cv::Mat grey = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
    if (data.cameras.empty())
      data.cameras.push_back({"fisheye", CameraRole::kProbe, KannalaBrandt{}, grey.cols, grey.rows});
    const double scale = std::sqrt(grey.cols * grey.rows / (640.0 * 480.0));
    cv::Mat small;
    cv::resize(grey, small, cv::Size(static_cast<int>(grey.cols / scale), static_cast<int>(grey.rows / scale)));
    std::vector<cv::Point2f> c;
    data.view_names.push_back(path.filename().string());
    if (!cv::findChessboardCorners(small, size, c, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
      continue;
    double d_min = HUGE_VAL;
    for (int r = 0; r < size.height; ++r) {
      for (int k = 0; k + 1 < size.width; ++k)
        d_min = std::min(d_min, cv::norm(c[r * size.width + k] - c[r * size.width + k + 1]));
    }
    const int radius = static_cast<int>(std::ceil(0.5 * d_min));
    const cv::TermCriteria term(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.1);
    cv::cornerSubPix(small, c, cv::Size(radius, radius), cv::Size(-1, -1), term);
    for (cv::Point2f& p : c) {
      p.x *= static_cast<float>(grey.cols) / small.cols;
      p.y *= static_cast<float>(grey.rows) / small.rows;
    }
    const int r2 = static_cast<int>(std::ceil(scale));
    cv::cornerSubPix(grey, c, cv::Size(r2, r2), cv::Size(-1, -1), term);
    PatternObservation o;
    o.camera = 0;
    o.view = data.NumViews() - 1;
    for (std::size_t i = 0; i < c.size(); ++i) {
      o.image_points.emplace_back(c[i].x, c[i].y);
      o.point_ids.push_back(static_cast<int>(i));
    }
    data.observations.push_back(std::move(o));
  }
  return data;
}

const CalibrationPattern kLeftPattern{PatternKind::kChessboard, 6, 9, 0.025, 0.0};
const CalibrationPattern kFisheyePattern{PatternKind::kChessboard, 6, 8, 0.108, 0.0};

// Reference (SOURCE.txt, left_intrinsics.yml): OpenCV calibrateCamera with CALIB_FIX_ASPECT_RATIO on the sample's
// corners (cornerSubPix half-window 11): fx = fy = 535.9157, cx = 342.2832, cy = 235.5708, RMS 0.3926 px.
// We estimate fx and fy separately (no aspect constraint), so each is compared with the reference's single f: on
// these views the free estimate has fx − fy ≈ 0.06 px, far below the 0.3 px bar, and OpenCV 4.6 free-aspect on the
// same corners gives 536.07 / 536.02 / 342.37 / 235.54 (SOURCE.txt), i.e. 0.16 px from the reference. The RMS bar
// 0.41 px is OpenCV 4.6's own 0.408 px on these corners.
// The reference is a plain least-squares estimate, so it is compared with ours run as one (no robust loss, no
// rejection). With the defaults, 6 corners of left02.jpg (pulled by the window, > 5σ) are rejected and fx moves to
// ~534.2 px, towards the 533.3 px of the clean corners of LeftChessboardDefault: printed, not asserted here.
TEST(RealSingleCamera, LeftChessboardWithReferenceCorners) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_chessboard_640x480");
  ImageObservationOptions options;
  options.detector.adapt_subpix_window = false;  // OpenCV's samples/cpp/calibration.cpp: half-window 11
  const CalibrationData data =
      ObservationsFromImages(LeftImages(dir), kLeftPattern, PinholeBrownConrady{}, "left", options);
  ASSERT_EQ(data.observations.size(), 13u);
  PrintResult("left, reference corners, defaults", Calibrate(data));
  CalibrationOptions least_squares;
  least_squares.bundle_adjustment.loss = RobustLoss::kNone;
  least_squares.bundle_adjustment.outlier_threshold_sigma = 0;
  const CalibrationResult r = Calibrate(data, least_squares);
  PrintResult("left, reference corners, least squares", r);
  const auto& K = r.estimate.intrinsics[0];
  EXPECT_NEAR(K[0], 535.9157, 0.3);
  EXPECT_NEAR(K[1], 535.9157, 0.3);
  EXPECT_NEAR(K[2], 342.2832, 0.3);
  EXPECT_NEAR(K[3], 235.5708, 0.3);
  EXPECT_LE(r.summary.rms_px, 0.41);
}

// lightcap's detector keeps the cornerSubPix window inside a square (left02.jpg has 22 px squares, which the fixed
// 23 px window overlaps): RMS drops from 0.41 to ~0.18 px and the focal moves by ~2.6 px from the reference, a
// change of the corners, not of the solver — OpenCV's calibrateCamera on the same corners agrees with ours within
// 0.3 px (the same bar as above).
TEST(RealSingleCamera, LeftChessboardDefault) {
  LIGHTCAP_REQUIRE_DATA(dir, "opencv_chessboard_640x480");
  const CalibrationData data = ObservationsFromImages(LeftImages(dir), kLeftPattern, PinholeBrownConrady{}, "left");
  ASSERT_EQ(data.observations.size(), 13u);
  const CalibrationResult r = Calibrate(data);
  PrintResult("left, lightcap corners", r);
  double cv_rms = 0;
  const cv::Matx33d Kcv = OpenCvPinhole(data, &cv_rms);
  std::printf("  OpenCV on the same corners: K %.4f %.4f %.4f %.4f RMS %.4f\n", Kcv(0, 0), Kcv(1, 1), Kcv(0, 2),
              Kcv(1, 2), cv_rms);
  const auto& K = r.estimate.intrinsics[0];
  EXPECT_NEAR(K[0], Kcv(0, 0), 0.3);
  EXPECT_NEAR(K[1], Kcv(1, 1), 0.3);
  EXPECT_NEAR(K[2], Kcv(0, 2), 0.3);
  EXPECT_NEAR(K[3], Kcv(1, 2), 0.3);
  EXPECT_LE(r.summary.rms_px, 0.41);
}

// Reference (SOURCE.txt, ost.yaml): cv::fisheye::calibrate with RECOMPUTE_EXTRINSIC | CHECK_COND | FIX_SKEW on ROS's
// corners: K = [290.050152, 289.392837, 399.938345, 273.885669]. Ours runs with default settings (no flags, no
// guesses). Bars from the issue: K within 0.5 px, RMS ≤ 0.70 px (OpenCV 4.6's fisheye calibration reaches 0.70).
TEST(RealSingleCamera, RosFisheyeWithReferenceCorners) {
  LIGHTCAP_REQUIRE_DATA(dir, "ros_fisheye_mono_800x503");
  const CalibrationData data = RosFisheyeCorners(FisheyeImages(dir), kFisheyePattern);
  ASSERT_EQ(data.observations.size(), 24u);
  const CalibrationResult r = Calibrate(data);
  PrintResult("fisheye, reference corners", r);
  const auto& K = r.estimate.intrinsics[0];
  EXPECT_NEAR(K[0], 290.050152, 0.5);
  EXPECT_NEAR(K[1], 289.392837, 0.5);
  EXPECT_NEAR(K[2], 399.938345, 0.5);
  EXPECT_NEAR(K[3], 273.885669, 0.5);
  EXPECT_LE(r.summary.rms_px, 0.70);
}

// lightcap's own corners (full-resolution cornerSubPix, window inside a square) are more consistent (RMS ~0.47 px
// against ~0.64 px for ROS's) and move fy by ~0.6 px from the reference; OpenCV's fisheye solver on the same
// corners must agree with ours within the same 0.5 px bar.
TEST(RealSingleCamera, RosFisheyeDefault) {
  LIGHTCAP_REQUIRE_DATA(dir, "ros_fisheye_mono_800x503");
  std::vector<ImageDetectionRecord> records;
  const CalibrationData data =
      ObservationsFromImages(FisheyeImages(dir), kFisheyePattern, KannalaBrandt{}, "fisheye", {}, &records);
  ASSERT_EQ(data.observations.size(), 24u);
  const CalibrationResult r = Calibrate(data);
  PrintResult("fisheye, lightcap corners", r);
  double cv_rms = 0;
  const cv::Matx33d Kcv = OpenCvFisheye(data, &cv_rms);
  std::printf("  OpenCV fisheye (with its flags) on the same corners: K %.4f %.4f %.4f %.4f RMS %.4f\n", Kcv(0, 0),
              Kcv(1, 1), Kcv(0, 2), Kcv(1, 2), cv_rms);
  const auto& K = r.estimate.intrinsics[0];
  EXPECT_NEAR(K[0], Kcv(0, 0), 0.5);
  EXPECT_NEAR(K[1], Kcv(1, 1), 0.5);
  EXPECT_NEAR(K[2], Kcv(0, 2), 0.5);
  EXPECT_NEAR(K[3], Kcv(1, 2), 0.5);
  EXPECT_LE(r.summary.rms_px, 0.70);
}

}  // namespace
}  // namespace lightcap::calib
