// Calibration outputs: calibration.yaml read back with σs, the summary's fields, the report's PNGs.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>

#include "common/base/error.h"
#include "common/io/calibration_file.h"
#include "common/io/text_file.h"
#include "host/calib/calibration_report.h"
#include "host/solve/pose_conversion.h"
#include "host/calib/synthetic_scene.h"
#include "tests/testing/test_support.h"

namespace lightcap::calib {
namespace {

using solve::ToRigid3d;

TEST(CalibrationOutputs, FilesRoundTrip) {
  SyntheticSceneOptions o;
  o.num_cameras = 3;
  o.num_views = 12;
  o.seed = testing::TestSeed();
  const SyntheticScene scene = MakeSyntheticScene(o);
  const CalibrationResult r = Calibrate(scene.data);
  const std::filesystem::path dir = testing::ScratchDir();
  const std::vector<std::string> files = WriteCalibrationOutputs(scene.data, r, dir);
  EXPECT_EQ(files.size(), 2u + 3u + 1u);  // yaml, summary, 3 residual plots, histogram
  const MultiCameraCalibration file = ReadCalibrationFile(dir / kCalibrationFile);
  ASSERT_EQ(file.cameras.size(), 3u);
  for (int c = 0; c < 3; ++c) {
    const CalibratedCamera& cam = file.cameras[c];
    EXPECT_EQ(cam.id, scene.data.cameras[c].id);
    EXPECT_EQ(cam.intrinsics.params, r.estimate.intrinsics[c]);  // 17 digits: bit-identical
    ASSERT_EQ(cam.intrinsics_sigma.size(), 9u);
    ASSERT_TRUE(cam.pose_sigma.has_value());
    for (int i = 0; i < 9; ++i)
      EXPECT_DOUBLE_EQ(cam.intrinsics_sigma[i], std::sqrt(r.summary.intrinsics_covariance[c](i, i)));
    for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ((*cam.pose_sigma)(i), std::sqrt(r.summary.pose_covariance[c](i, i)));
    const Rigid3d T = ToRigid3d(cam.T_world_cam);
    EXPECT_LT((T.translation - r.estimate.T_world_cam[c].translation).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(*cam.rms_px, r.summary.camera_rms_px[c]);
  }
  const std::string summary = ReadTextFile(dir / kCalibrationSummaryFile);
  for (const char* key : {"format: lightcap.calibration_summary/1", "chi_square:", "variance_factor:", "cameras:",
                          "params_sigma:", "pose_sigma:", "views:", "world_reference: true", "rejected:", "notes:"}) {
    EXPECT_NE(summary.find(key), std::string::npos) << key;
  }
  for (const std::string& f : files) {
    if (f.size() > 4 && f.substr(f.size() - 4) == ".png") {
      EXPECT_FALSE(cv::imread((dir / f).string()).empty()) << f;
    }
  }
  std::filesystem::remove_all(dir);
}

// A rational-model camera goes into calibration.yaml as pinhole_rational with its 12 parameters and σs, and reads
// back bit-identically (docs/formats.md).
TEST(CalibrationOutputs, RationalModelWrittenToCalibrationFile) {
  SyntheticSceneOptions o;
  o.num_cameras = 2;
  o.num_views = 10;
  o.model = PinholeRational{};
  o.seed = testing::TestSeed();
  const SyntheticScene scene = MakeSyntheticScene(o);
  const CalibrationResult r = Calibrate(scene.data);
  const std::filesystem::path dir = testing::ScratchDir();
  WriteCalibrationOutputs(scene.data, r, dir);
  const MultiCameraCalibration file = ReadCalibrationFile(dir / kCalibrationFile);
  ASSERT_EQ(file.cameras.size(), 2u);
  for (int c = 0; c < 2; ++c) {
    const CalibratedCamera& cam = file.cameras[c];
    EXPECT_EQ(CameraModelName(cam.intrinsics.model), "pinhole_rational");
    EXPECT_EQ(cam.intrinsics.params, r.estimate.intrinsics[c]);  // 17 digits: bit-identical
    EXPECT_EQ(cam.intrinsics_sigma.size(), 12u);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lightcap::calib
