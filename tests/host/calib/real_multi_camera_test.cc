// Real multi-camera calibration: OpenCV's 3cams-one-line detections, no initial guesses, against OpenCV's reference.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>

#include "common/geometry/rotation.h"
#include "host/calib/calibrator.h"
#include "host/calib/session_input.h"
#include "host/import/session_import.h"
#include "tests/testing/test_support.h"

namespace lightcap::calib {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// OpenCV's multiview JSON files (SOURCE.txt: one camera per file, nodes frame_<i> with 88 centres) as a user gets
// them into lightcap: imported into a session folder (host/import, what `lightcap import --opencv-multiview` runs)
// and read back as any session (ReadSessionObservations, no floor view: the world is cam_0's frame). studio.yaml
// has no rational model, so the model is set on the calibration input afterwards.
CalibrationData LoadMultiview(const std::filesystem::path& dir, const std::vector<std::string>& cameras,
                              const CalibrationModel& model) {
  const CalibrationPattern pattern{PatternKind::kAsymmetricCircles, 11, 8, 0.04, 0.02};
  import::CameraSources files;
  for (const std::string& c : cameras) files.emplace_back(c, dir / (c + ".json"));
  const std::vector<import::ImportedCamera> imported = import::ReadOpenCvMultiview(files, pattern, 1920, 1080);
  const std::filesystem::path session = testing::ScratchDir() / "3cams-session";
  import::WriteImportedSession(session, import::BuildStudio(imported, pattern, PinholeBrownConrady{}), imported, true);
  const session::SessionPaths paths(session);
  SessionInputOptions input;
  input.floor_view = std::nullopt;
  SessionInputReport report;
  CalibrationData data = ReadSessionObservations(paths, session::ReadSessionStudio(paths), input, &report);
  for (CameraToCalibrate& c : data.cameras) c.model = model;
  return data;
}

// Reference (SOURCE.txt): OpenCV 5's calibrateMultiview with CALIB_RATIONAL_MODEL, x_c = R·x_0 + T.
struct ReferencePose {
  const char* camera;
  Eigen::Matrix3d R_c_0;
  Eigen::Vector3d T;
};

std::vector<ReferencePose> References() {
  return {{"cam_1",
           (Eigen::Matrix3d() << 0.9996914489704484, -0.01160060078752197, -0.02196435559568884, 0.012283315339906,
            0.9994374509454836, 0.03120739995344806, 0.02158997497973892, -0.03146756598408248, 0.9992715673286274)
               .finished(),
           Eigen::Vector3d(0.5078811293323259, 0.002753469433719865, 0.02413521839310227)},
          {"cam_3",
           (Eigen::Matrix3d() << 0.9988848194142131, -0.0255827884561986, -0.03968171466355882, 0.0261796234191418,
            0.999550713317242, 0.0145944792515729, 0.03929051872229011, -0.0156170561181697, 0.9991057815350362)
               .finished(),
           Eigen::Vector3d(1.007213763725429, 0.01645068247976361, 0.05394643957910365)}};
}

// Rotation (degrees) and camera-centre (millimetres) differences from the reference, as OpenCV's test compares
// them: rotations R_c_0, centres −Rᵀ·T in cam_0's frame (our world, no reference view given).
void PoseErrors(const CalibrationResult& r, int camera, const ReferencePose& ref, double* rot_deg, double* centre_mm) {
  const Rigid3d& T_0_c = r.estimate.T_world_cam[camera];
  *rot_deg = RotationAngle(Eigen::Matrix3d(T_0_c.rotation.toRotationMatrix().transpose()), ref.R_c_0) * kRadToDeg;
  *centre_mm = (T_0_c.translation - (-ref.R_c_0.transpose() * ref.T)).norm() * 1e3;
}

class RealMultiCamera : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::filesystem::path dir = testing::FindData("opencv_multiview_acircles/3cams-one-line");
    if (dir.empty()) return;
    // The rational model: this set's wide-angle lenses (k1 ≈ −0.37) leave 0.34–0.52 px RMS with five coefficients
    // (OpenCV alike), 0.16–0.20 px with the rational denominator, which the reference used.
    data_ = new CalibrationData(LoadMultiview(dir, {"cam_0", "cam_1", "cam_3"}, PinholeRational{}));
    joint_ = new CalibrationResult(Calibrate(*data_));
    CalibrationOptions opencv_procedure;
    opencv_procedure.joint_intrinsics = false;
    separate_ = new CalibrationResult(Calibrate(*data_, opencv_procedure));
  }
  static void TearDownTestSuite() {
    delete data_;
    delete joint_;
    delete separate_;
  }
  void SetUp() override {
    if (data_ == nullptr) GTEST_SKIP() << testing::MissingDataMessage("opencv_multiview_acircles/3cams-one-line");
  }

  static void Print(const char* what, const CalibrationResult& r) {
    std::printf("%s: RMS %.4f px, %zu rejected, variance factor %.4f\n", what, r.summary.rms_px,
                r.summary.rejected.size(), r.summary.variance_factor);
    for (int c = 0; c < data_->NumCameras(); ++c) {
      const auto& K = r.estimate.intrinsics[c];
      std::printf("  %s: start %s %.0f px, K %.2f %.2f %.2f %.2f, RMS %.4f px\n", data_->cameras[c].id.c_str(),
                  r.init[c].focal_source.c_str(), r.init[c].initial_focal_px, K[0], K[1], K[2], K[3],
                  r.summary.camera_rms_px[c]);
    }
    const std::vector<ReferencePose> refs = References();
    for (int c = 1; c < 3; ++c) {
      double rot = 0, centre = 0;
      PoseErrors(r, c, refs[c - 1], &rot, &centre);
      const auto& P = r.summary.pose_covariance[c];
      std::printf(
          "  %s: rotation %.4f deg, centre %.3f mm from the reference; σ rotation %.4f deg, σ position %.3f mm\n",
          refs[c - 1].camera, rot, centre, std::sqrt(P.topLeftCorner<3, 3>().trace()) * kRadToDeg,
          std::sqrt(P.bottomRightCorner<3, 3>().trace()) * 1e3);
    }
  }

  static CalibrationData* data_;
  static CalibrationResult* joint_;
  static CalibrationResult* separate_;
};

CalibrationData* RealMultiCamera::data_ = nullptr;
CalibrationResult* RealMultiCamera::joint_ = nullptr;
CalibrationResult* RealMultiCamera::separate_ = nullptr;

// No initial guesses: every camera starts from the focal-length candidates of intrinsics_init.h. OpenCV 4.6's
// calibrateCamera with its default initialisation ends at fx ≈ 4150 px (RMS 6.4 px) on cam_3; the fx band
// [1000, 1300] px holds the three cameras' ~1130–1145 px with room, and excludes that failure.
TEST_F(RealMultiCamera, NoGuessesFindsEveryFocal) {
  for (const CalibrationResult* r : {joint_, separate_}) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_GT(r->estimate.intrinsics[c][0], 1000.0) << data_->cameras[c].id;
      EXPECT_LT(r->estimate.intrinsics[c][0], 1300.0) << data_->cameras[c].id;
    }
  }
}

// OpenCV's multiview procedure (per-camera intrinsics, then poses): the bars, RMS ≤ 0.2 px and poses
// within 0.05° / 1 mm of the reference (OpenCV's own test bar is 0.3 px and 1° / 1 cm).
TEST_F(RealMultiCamera, OpenCvProcedureMatchesReference) {
  Print("per-camera intrinsics, joint poses", *separate_);
  EXPECT_LE(separate_->summary.rms_px, 0.2);
  const std::vector<ReferencePose> refs = References();
  for (int c = 1; c < 3; ++c) {
    double rot = 0, centre = 0;
    PoseErrors(*separate_, c, refs[c - 1], &rot, &centre);
    EXPECT_LE(rot, 0.05) << refs[c - 1].camera;
    EXPECT_LE(centre, 1.0) << refs[c - 1].camera;
  }
}

// The default, one bundle adjustment over all intrinsics and poses (DESIGN §2.1): RMS ≤ 0.2 px. Its poses are a
// different estimator's: moving the intrinsics with the cross-camera constraints shifts cam_1 by ~0.09° / 1.3 mm and
// cam_3 by ~0.03° / 1.4 mm from the reference, 5–7 times this solution's own σ — model error (circle-centre
// perspective bias, the rational model's fit at the edges) that the two estimators absorb differently, not noise.
// They are checked against OpenCV's own test bar for a different estimator on this set, 1° / 1 cm.
TEST_F(RealMultiCamera, JointAdjustmentWithinOpenCvBar) {
  Print("joint bundle adjustment", *joint_);
  EXPECT_LE(joint_->summary.rms_px, 0.2);
  EXPECT_TRUE(joint_->summary.covariance_ok) << joint_->summary.covariance_message;
  const std::vector<ReferencePose> refs = References();
  for (int c = 1; c < 3; ++c) {
    double rot = 0, centre = 0;
    PoseErrors(*joint_, c, refs[c - 1], &rot, &centre);
    EXPECT_LE(rot, 1.0) << refs[c - 1].camera;
    EXPECT_LE(centre, 10.0) << refs[c - 1].camera;
  }
}

}  // namespace
}  // namespace lightcap::calib
