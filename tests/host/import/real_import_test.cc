// Real recordings through `lightcap import` + `lightcap calibrate`, both run as processes:
//  * OpenCV's stereo pair left01–14 / right01–14 as a synchronised set, against OpenCV 4.6's calibrateCamera and
//    stereoCalibrate run here on the very detections import logged;
//  * OpenCV's 3cams-one-line multiview detection files, against OpenCV's reference poses and the library-level
//    calibration of the same session.
#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <yaml-cpp/yaml.h>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "common/geometry/rotation.h"
#include "common/io/calibration_file.h"
#include "common/session/session_log.h"
#include "host/calib/calibrator.h"
#include "host/calib/session_input.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

testing::CommandResult Lightcap(const std::string& args) {
  return testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " " + args);
}

// Per camera id, per view (FeatureFrame.frame_index), the pattern points logged (nullopt: not seen).
using LoggedViews = std::map<std::string, std::vector<std::optional<std::vector<cv::Point2f>>>>;

LoggedViews ReadLoggedViews(const std::filesystem::path& session) {
  session::SessionLogReader reader{session::SessionPaths(session)};
  std::map<std::string, std::string> camera_of_unit;
  LoggedViews views;
  v1::SessionRecord r;
  while (reader.Next(&r)) {
    if (!r.has_envelope()) continue;
    const v1::Envelope& e = r.envelope();
    if (e.has_hello()) camera_of_unit[e.header().unit_id()] = e.hello().camera_id();
    if (!e.has_features()) continue;
    auto& list = views[camera_of_unit.at(e.header().unit_id())];
    list.resize(std::max<std::size_t>(list.size(), e.features().frame_index() + 1));
    if (!e.features().has_pattern()) continue;
    std::vector<cv::Point2f> points;
    for (int i = 0; i + 1 < e.features().pattern().xy_size(); i += 2)
      points.emplace_back(e.features().pattern().xy(i), e.features().pattern().xy(i + 1));
    list[e.features().frame_index()] = points;
  }
  return views;
}

const CalibratedCamera& CameraOf(const MultiCameraCalibration& c, const std::string& id) {
  const CalibratedCamera* cam = c.FindCamera(id);
  if (cam == nullptr) throw std::runtime_error("no camera " + id + " in the calibration");
  return *cam;
}

// Rotation (degrees) and translation (millimetres) between T_a_b and (R, t).
void PoseDifference(const Rigid3d& T_a_b, const cv::Matx33d& R, const cv::Vec3d& t, double* deg, double* mm) {
  Eigen::Matrix3d Re;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Re(i, j) = R(i, j);
  *deg = RotationAngle(Eigen::Matrix3d(T_a_b.rotation.toRotationMatrix()), Re) * kRadToDeg;
  *mm = (T_a_b.translation - Eigen::Vector3d(t[0], t[1], t[2])).norm() * 1e3;
}

// ---------------------------------------------------------------------------------------------------------------
// The stereo pair.

struct OpenCvStereo {
  cv::Matx33d K[2];         // calibrateCamera per camera
  cv::Matx33d K_stereo[2];  // after stereoCalibrate (= K unless the intrinsics were free there)
  cv::Mat D[2];
  cv::Mat sigma[2];  // calibrateCamera's stdDeviationsIntrinsics (fx fy cx cy k1 k2 p1 p2 k3 …)
  int points[2] = {0, 0};  // the points calibrateCamera used
  int views[2] = {0, 0};
  double rms[2] = {0, 0};
  cv::Matx33d R;  // x_right = R·x_left + T (stereoCalibrate's convention)
  cv::Vec3d T;
  double stereo_rms = 0;
  int views_both = 0;
};

// (camera id, view, point) of the points a calibration rejected as outliers (calibration_summary.yaml `rejected`).
using PointSet = std::set<std::tuple<std::string, int, int>>;

PointSet RejectedPoints(const std::filesystem::path& summary) {
  PointSet out;
  for (const YAML::Node& r : YAML::LoadFile(summary.string())["rejected"]) {
    const std::string view = r["view"].as<std::string>();  // "view_NNNN"
    out.emplace(r["camera"].as<std::string>(), std::stoi(view.substr(5)), r["point"].as<int>());
  }
  return out;
}

// The view's board and image points of `cameras` with the points in `drop` left out (for every camera: stereo
// calibration needs the same object points in both).
void ViewPoints(const LoggedViews& views, const std::vector<std::string>& cameras, int v,
                const std::vector<cv::Point3f>& board, const PointSet& drop, std::vector<cv::Point3f>* object,
                std::vector<std::vector<cv::Point2f>>* image) {
  image->assign(cameras.size(), {});
  for (int i = 0; i < static_cast<int>(board.size()); ++i) {
    bool dropped = false;
    for (const std::string& c : cameras) dropped = dropped || drop.count({c, v, i}) > 0;
    if (dropped) continue;
    object->push_back(board[static_cast<std::size_t>(i)]);
    for (std::size_t c = 0; c < cameras.size(); ++c) (*image)[c].push_back((*views.at(cameras[c])[v])[i]);
  }
}

// OpenCV 4.6 on the logged detections without the points in `drop`: calibrateCamera per camera (the per-camera
// reference), then stereoCalibrate on the views both cameras saw, started from those intrinsics, with
// `stereo_flags` (CALIB_FIX_INTRINSIC: OpenCV's stereo procedure; CALIB_USE_INTRINSIC_GUESS: one joint adjustment).
OpenCvStereo RunOpenCv(const LoggedViews& views, const std::vector<cv::Point3f>& board, cv::Size size,
                       const PointSet& drop, int stereo_flags) {
  const cv::TermCriteria term(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-14);
  OpenCvStereo out;
  const std::vector<std::string> ids = {"left", "right"};
  for (int c = 0; c < 2; ++c) {
    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> image;
    for (int v = 0; v < static_cast<int>(views.at(ids[c]).size()); ++v) {
      if (!views.at(ids[c])[v]) continue;
      std::vector<std::vector<cv::Point2f>> one;
      object.emplace_back();
      ViewPoints(views, {ids[c]}, v, board, drop, &object.back(), &one);
      image.push_back(one[0]);
    }
    cv::Mat K;
    std::vector<cv::Mat> r, t;
    out.views[c] = static_cast<int>(object.size());
    for (const auto& o : object) out.points[c] += static_cast<int>(o.size());
    cv::Mat sigma_extrinsics, per_view;
    out.rms[c] = cv::calibrateCamera(object, image, size, K, out.D[c], r, t, out.sigma[c], sigma_extrinsics,
                                             per_view, 0, term);
    out.K[c] = cv::Matx33d(K);
  }
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left, right;
  for (int v = 0; v < static_cast<int>(views.at("left").size()); ++v) {
    if (!views.at("left")[v] || !views.at("right")[v]) continue;
    std::vector<std::vector<cv::Point2f>> both;
    object.emplace_back();
    ViewPoints(views, ids, v, board, drop, &object.back(), &both);
    left.push_back(both[0]);
    right.push_back(both[1]);
  }
  out.views_both = static_cast<int>(object.size());
  cv::Mat K1(out.K[0]), K2(out.K[1]), D1 = out.D[0].clone(), D2 = out.D[1].clone(), R, T, E, F;
  out.stereo_rms = cv::stereoCalibrate(object, left, right, K1, D1, K2, D2, size, R, T, E, F, stereo_flags, term);
  out.K_stereo[0] = cv::Matx33d(K1);
  out.K_stereo[1] = cv::Matx33d(K2);
  out.R = cv::Matx33d(R);
  out.T = cv::Vec3d(T.at<double>(0), T.at<double>(1), T.at<double>(2));
  return out;
}

class RealStereoImport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::filesystem::path data = testing::FindData("opencv_chessboard_640x480");
    if (data.empty()) return;
    dir_ = new std::filesystem::path(testing::ScratchDir());
    // The synchronised set: two folders of links to the data (OpenCV ships no left10/right10).
    for (const char* side : {"left", "right"}) {
      std::filesystem::create_directories(*dir_ / side);
      for (int i = 1; i <= 14; ++i) {
        if (i == 10) continue;
        char name[32];
        std::snprintf(name, sizeof(name), "%s%02d.jpg", side, i);
        std::filesystem::create_symlink(data / name, *dir_ / side / name);
      }
    }
    const std::string session = (*dir_ / "session").string();
    import_ = new testing::CommandResult(Lightcap("import --out " + session + " --pattern chessboard:6x9:0.025" +
                                                  " --camera left " + (*dir_ / "left").string() + " --camera right " +
                                                  (*dir_ / "right").string()));
    joint_ = new testing::CommandResult(Lightcap("calibrate " + session + " --out " + session + "/joint"));
    separate_ = new testing::CommandResult(
        Lightcap("calibrate " + session + " --per-camera-intrinsics --out " + session + "/separate"));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete import_;
    delete joint_;
    delete separate_;
  }
  void SetUp() override {
    if (dir_ == nullptr) GTEST_SKIP() << testing::MissingDataMessage("opencv_chessboard_640x480");
    ASSERT_EQ(import_->exit_code, 0) << import_->err;
  }

  static std::filesystem::path Session() { return *dir_ / "session"; }

  static OpenCvStereo OpenCv(const PointSet& drop, int stereo_flags) {
    std::vector<cv::Point3f> board;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 9; ++j) board.emplace_back(0.025f * j, 0.025f * i, 0.0f);
    return RunOpenCv(ReadLoggedViews(Session()), board, cv::Size(640, 480), drop, stereo_flags);
  }

  // Our K of camera k and the right camera's pose from the left against OpenCV's; prints them, and with `check` the
  // issue's bars (0.3 px; 0.05° / 0.5 mm).
  static void Against(const char* what, const MultiCameraCalibration& c, const OpenCvStereo& cv, bool joint,
                      bool check) {
    std::printf("  against OpenCV on %s:\n", what);
    const char* ids[2] = {"left", "right"};
    for (int k = 0; k < 2; ++k) {
      const std::vector<double>& p = CameraOf(c, ids[k]).intrinsics.params;
      const cv::Matx33d& K = joint ? cv.K_stereo[k] : cv.K[k];
      std::printf("    %-5s ours %.3f %.3f %.3f %.3f; OpenCV %s %.3f %.3f %.3f %.3f (calibrateCamera RMS %.4f px)\n",
                  ids[k], p[0], p[1], p[2], p[3], joint ? "stereoCalibrate" : "calibrateCamera", K(0, 0), K(1, 1),
                  K(0, 2), K(1, 2), cv.rms[k]);
      if (!check) continue;
      if (!joint) {
        // The per-camera procedure's intrinsics σ are its single-camera adjustment's, as calibrateCamera's: the same
        // Gauss–Newton covariance of the same least-squares problem (same points, solutions 0.001 px apart),
        // scaled by the residual variance SSR / (residuals − parameters). OpenCV 4.6 divides by (points −
        // parameters) instead — half the residuals (opencv/opencv#19803, fixed by #22992 after 4.6) — so its σ
        // are √((2N − p)/(N − p)) too large; with that factor the two must agree to 1 % (the solutions agree to
        // 0.001 px; only the last iterations' convergence differs).
        const std::vector<double>& sigma = CameraOf(c, ids[k]).intrinsics_sigma;
        ASSERT_EQ(sigma.size(), p.size()) << ids[k];
        const double params = 9 + 6.0 * cv.views[k], n = cv.points[k];
        const double opencv_bug = std::sqrt((2 * n - params) / (n - params));
        for (int i = 0; i < 4; ++i) {
          const double theirs = cv.sigma[k].at<double>(i) / opencv_bug;
          std::printf("      sigma[%d] ours %.4f, OpenCV 4.6 %.4f / %.4f = %.4f\n", i, sigma[i],
                      cv.sigma[k].at<double>(i), opencv_bug, theirs);
          EXPECT_GT(sigma[i], 0.0) << ids[k] << " " << i;
          EXPECT_NEAR(sigma[i] / theirs, 1.0, 0.01) << ids[k] << " " << i;
        }
      }
      EXPECT_NEAR(p[0], K(0, 0), 0.3) << ids[k];
      EXPECT_NEAR(p[1], K(1, 1), 0.3) << ids[k];
      EXPECT_NEAR(p[2], K(0, 2), 0.3) << ids[k];
      EXPECT_NEAR(p[3], K(1, 2), 0.3) << ids[k];
    }
    const Rigid3d T_right_left = CameraOf(c, "right").T_world_cam.Inverse() * CameraOf(c, "left").T_world_cam;
    double deg = 0, mm = 0;
    PoseDifference(T_right_left, cv.R, cv.T, &deg, &mm);
    std::printf(
        "    right from left: ours t (%.2f, %.2f, %.2f) mm; stereoCalibrate (%d views, RMS %.4f px) "
        "t (%.2f, %.2f, %.2f) mm; difference %.4f deg, %.3f mm\n",
        T_right_left.translation.x() * 1e3, T_right_left.translation.y() * 1e3, T_right_left.translation.z() * 1e3,
        cv.views_both, cv.stereo_rms, cv.T[0] * 1e3, cv.T[1] * 1e3, cv.T[2] * 1e3, deg, mm);
    if (!check) return;
    EXPECT_LE(deg, 0.05);
    EXPECT_LE(mm, 0.5);
  }

  // OpenCV on every logged detection (printed), then on the same detections without the points our calibration
  // rejected as outliers (checked): see the tests below for why.
  static void Compare(const char* what, const testing::CommandResult& run, const std::string& out_dir, bool joint) {
    ASSERT_EQ(run.exit_code, 0) << run.err;
    std::printf("%s:\n%s", what, run.out.c_str());
    const MultiCameraCalibration c = ReadCalibrationFile(Session() / out_dir / "calibration.yaml");
    const PointSet rejected = RejectedPoints(Session() / out_dir / "calibration_summary.yaml");
    const int flags = joint ? cv::CALIB_USE_INTRINSIC_GUESS : cv::CALIB_FIX_INTRINSIC;
    Against("every detection", c, OpenCv({}, flags), joint, false);
    for (const auto& [camera, view, point] : rejected)
      std::printf("  rejected by lightcap: %s view %d point %d\n", camera.c_str(), view, point);
    Against("the points lightcap kept", c, OpenCv(rejected, flags), joint, true);
  }

  static std::filesystem::path* dir_;
  static testing::CommandResult* import_;
  static testing::CommandResult* joint_;
  static testing::CommandResult* separate_;
};

std::filesystem::path* RealStereoImport::dir_ = nullptr;
testing::CommandResult* RealStereoImport::import_ = nullptr;
testing::CommandResult* RealStereoImport::joint_ = nullptr;
testing::CommandResult* RealStereoImport::separate_ = nullptr;

TEST_F(RealStereoImport, ImportFindsThePatternInEveryView) {
  EXPECT_NE(import_->out.find("left: pattern found in 13 of 13 images\nright: pattern found in 13 of 13 images\n"),
            std::string::npos)
      << import_->out;
  // Progress per camera on stderr (a pipe here: one line per finished camera, docs/cli.md "Progress").
  EXPECT_EQ(import_->err, "left: detecting the pattern 13/13\nright: detecting the pattern 13/13\n");
  const LoggedViews views = ReadLoggedViews(Session());
  ASSERT_EQ(views.size(), 2u);
  for (const auto& [id, list] : views) {
    ASSERT_EQ(list.size(), 13u) << id;
    for (const auto& v : list) EXPECT_TRUE(v && v->size() == 54u) << id;
  }
}

// The same pair imported with a studio description (docs/import.md's stereo.yaml) instead of --pattern: the same
// log, byte for byte (no clock and no randomness in an import), and that studio in the session.
TEST_F(RealStereoImport, StudioFileGivesTheSameLog) {
  const std::filesystem::path studio = *dir_ / "stereo.yaml";
  std::ofstream(studio) << "format: lightcap.studio/1\nname: stereo\ncameras:\n"
                           "  - {id: left, role: witness, intrinsics: {model: pinhole_brown_conrady, image_width: 640, "
                           "image_height: 480}}\n"
                           "  - {id: right, role: witness, intrinsics: {model: pinhole_brown_conrady, image_width: "
                           "640, image_height: 480}}\n"
                           "pattern: {kind: chessboard, rows: 6, cols: 9, spacing_m: 0.025}\n";
  const std::filesystem::path other = *dir_ / "with-studio";
  const testing::CommandResult r =
      Lightcap("import --out " + other.string() + " --studio " + studio.string() + " --camera left " +
               (*dir_ / "left").string() + " --camera right " + (*dir_ / "right").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto bytes = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(other / "log/features.lclog"), bytes(Session() / "log/features.lclog"));
  EXPECT_EQ(session::ReadSessionStudio(session::SessionPaths(other)).name, "stereo");
}

// OpenCV's procedure: each camera's intrinsics alone, then the poses (calibrate --per-camera-intrinsics), against
// calibrateCamera per camera and stereoCalibrate with CALIB_FIX_INTRINSIC.
// On every detection the bars do not hold (measured: right's cx 1.03 px, cy 0.29 px off; pose 0.109° /
// 0.19 mm): calibrate rejects two of right's corners as > 5σ outliers (view 1 point 0: 2.9 px, view 4 point 45:
// 3.5 px), which OpenCV's plain least squares keeps and which pull its right camera. Without those two points
// OpenCV and lightcap must agree within the bars: the solvers agree, the difference is the outlier handling.
TEST_F(RealStereoImport, PerCameraProcedureMatchesOpenCv) {
  Compare("per-camera intrinsics", *separate_, "separate", false);
}

// The default: one bundle adjustment over both cameras' intrinsics and the poses, against OpenCV's joint
// stereoCalibrate (CALIB_USE_INTRINSIC_GUESS from calibrateCamera), both without the rejected points (measured:
// K within 0.06 px, pose 0.005° / 0.004 mm; on every detection right's cx is 0.90 px off and the rotation 0.085°).
// A joint estimate is not calibrateCamera's per camera: left's fx is 534.21 here, 533.30 alone (OpenCV's joint
// stereoCalibrate moves it the same way, to 534.24).
TEST_F(RealStereoImport, JointCalibrationMatchesOpenCv) { Compare("joint bundle adjustment", *joint_, "joint", true); }

// ---------------------------------------------------------------------------------------------------------------
// OpenCV's 3cams-one-line detection files.

// Reference (SOURCE.txt): OpenCV 5's calibrateMultiview, x_c = R·x_0 + T.
struct ReferencePose {
  const char* camera;
  cv::Matx33d R;
  cv::Vec3d T;
};

const ReferencePose kReferences[] = {
    {"cam_1",
     {0.9996914489704484, -0.01160060078752197, -0.02196435559568884, 0.012283315339906, 0.9994374509454836,
      0.03120739995344806, 0.02158997497973892, -0.03146756598408248, 0.9992715673286274},
     {0.5078811293323259, 0.002753469433719865, 0.02413521839310227}},
    {"cam_3",
     {0.9988848194142131, -0.0255827884561986, -0.03968171466355882, 0.0261796234191418, 0.999550713317242,
      0.0145944792515729, 0.03929051872229011, -0.0156170561181697, 0.9991057815350362},
     {1.007213763725429, 0.01645068247976361, 0.05394643957910365}}};

// One camera's pose against OpenCV's reference (rotation R_c_0; centre −Rᵀ·T in cam_0's frame, as OpenCV's test
// and the library-level one compare them) and against calib::Calibrate on the same session.
struct MultiviewPose {
  double deg = 0, mm = 0;          // against the reference
  double lib_deg = 0, lib_mm = 0;  // CLI against library
};

// 3cams-one-line through `lightcap import --model MODEL` and `lightcap calibrate --per-camera-intrinsics` (OpenCV's
// procedure) as processes, and calib::Calibrate run here on the session import wrote (same model, same options).
// Checks what does not depend on the model (the frame counts, CLI = library to the file's 17 digits) and returns
// the poses of cam_1 and cam_3 and the overall RMS for the caller's bars.
void RunMultiview(const std::filesystem::path& data, const std::string& model, MultiviewPose poses[2],
                  double* rms_px) {
  const std::filesystem::path session = testing::ScratchDir() / ("session_" + model);
  std::string args =
      "import --out " + session.string() + " --pattern acircles:11x8:0.04 --size 1920x1080 --model " + model;
  for (const char* id : {"cam_0", "cam_1", "cam_3"})
    args += std::string(" --opencv-multiview ") + id + " " + (data / (std::string(id) + ".json")).string();
  const testing::CommandResult imported = Lightcap(args);
  ASSERT_EQ(imported.exit_code, 0) << imported.err;
  EXPECT_NE(imported.out.find("cam_0: pattern found in 45 of 97 frames\ncam_1: pattern found in 48 of 97 frames\n"
                              "cam_3: pattern found in 44 of 97 frames\n"),
            std::string::npos)
      << imported.out;
  const testing::CommandResult run =
      Lightcap("calibrate " + session.string() + " --no-floor-view --per-camera-intrinsics");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::printf("%s", run.out.c_str());

  const session::SessionPaths paths(session);
  const Studio studio = session::ReadSessionStudio(paths);
  for (const StudioCamera& cam : studio.cameras) EXPECT_EQ(CameraModelName(cam.intrinsics.model), model) << cam.id;
  calib::SessionInputOptions input;
  input.floor_view = std::nullopt;
  calib::SessionInputReport report;
  const calib::CalibrationData lib_data = calib::ReadSessionObservations(paths, studio, input, &report);
  calib::CalibrationOptions options;
  options.joint_intrinsics = false;
  const calib::CalibrationResult lib = calib::Calibrate(lib_data, options);

  const MultiCameraCalibration c = ReadCalibrationFile(paths.OutDir() / "calibration.yaml");
  const Rigid3d& T_w_0 = CameraOf(c, "cam_0").T_world_cam;
  for (int r = 0; r < 2; ++r) {
    const ReferencePose& ref = kReferences[r];
    const CalibratedCamera& cam = CameraOf(c, ref.camera);
    EXPECT_EQ(CameraModelName(cam.intrinsics.model), model) << ref.camera;
    const Rigid3d T_c_0 = cam.T_world_cam.Inverse() * T_w_0;
    MultiviewPose& p = poses[r];
    PoseDifference(T_c_0, ref.R, ref.T, &p.deg, &p.mm);
    const cv::Vec3d centre = -(ref.R.t() * ref.T);
    p.mm = (T_c_0.Inverse().translation - Eigen::Vector3d(centre[0], centre[1], centre[2])).norm() * 1e3;
    const int k = r + 1;  // data order: cam_0, cam_1, cam_3
    const Rigid3d lib_T_c_0 = lib.estimate.T_world_cam[k].Inverse() * lib.estimate.T_world_cam[0];
    p.lib_deg = RotationAngle(T_c_0.rotation, lib_T_c_0.rotation) * kRadToDeg;
    p.lib_mm = (T_c_0.translation - lib_T_c_0.translation).norm() * 1e3;
    std::printf("  %s (%s) vs OpenCV's reference: %.4f deg, centre %.3f mm; CLI vs library: %.2e deg, %.2e mm\n",
                ref.camera, model.c_str(), p.deg, p.mm, p.lib_deg, p.lib_mm);
    // The same computation on the same numbers: only the file's 17-digit round trip separates them.
    EXPECT_LE(p.lib_deg, 1e-9) << ref.camera;
    EXPECT_LE(p.lib_mm, 1e-9) << ref.camera;
    ASSERT_TRUE(cam.rms_px.has_value());
    EXPECT_NEAR(*cam.rms_px, lib.summary.camera_rms_px[static_cast<std::size_t>(k)], 1e-9) << ref.camera;
  }
  *rms_px = YAML::LoadFile((paths.OutDir() / "calibration_summary.yaml").string())["rms_px"].as<double>();
  EXPECT_NEAR(*rms_px, lib.summary.rms_px, 1e-9);
  std::printf("  %s: RMS %.4f px (library %.4f px) over the same session\n", model.c_str(), *rms_px,
              lib.summary.rms_px);
}

// The model OpenCV's reference was computed with (CALIB_RATIONAL_MODEL), set in the studio by import's --model:
// docs/calibration.md's bars for this set, RMS ≤ 0.2 px and poses within 0.05° / 1 mm of the reference (the
// library-level figures with this model and procedure: RMS 0.183 px, cam_1 0.024° / 0.10 mm, cam_3 0.0005° /
// 0.013 mm).
TEST(RealMultiviewImport, RationalModelReachesOpenCvsReference) {
  LIGHTCAP_REQUIRE_DATA(data, "opencv_multiview_acircles/3cams-one-line");
  MultiviewPose poses[2];
  double rms_px = 0;
  ASSERT_NO_FATAL_FAILURE(RunMultiview(data, "pinhole_rational", poses, &rms_px));
  EXPECT_LE(rms_px, 0.2);
  for (int r = 0; r < 2; ++r) {
    EXPECT_LE(poses[r].deg, 0.05) << kReferences[r].camera;
    EXPECT_LE(poses[r].mm, 1.0) << kReferences[r].camera;
  }
}

// Five coefficients on these wide-angle lenses (k1 ≈ −0.37): the processes still give exactly what the library
// gives, and OpenCV's own test bar for its reference (1° / 1 cm) holds; the 0.05° / 1 mm bar needs the rational
// model (measured: cam_1 0.063° / 3.1 mm, cam_3 0.198° / 7.5 mm).
TEST(RealMultiviewImport, BrownConradyProcessesGiveTheLibraryFigures) {
  LIGHTCAP_REQUIRE_DATA(data, "opencv_multiview_acircles/3cams-one-line");
  MultiviewPose poses[2];
  double rms_px = 0;
  ASSERT_NO_FATAL_FAILURE(RunMultiview(data, "pinhole_brown_conrady", poses, &rms_px));
  for (int r = 0; r < 2; ++r) {
    EXPECT_LE(poses[r].deg, 1.0) << kReferences[r].camera;
    EXPECT_LE(poses[r].mm, 10.0) << kReferences[r].camera;
  }
}

}  // namespace
}  // namespace lightcap
