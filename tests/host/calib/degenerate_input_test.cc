// Degenerate calibration inputs: a clear one-line message naming the camera or view, no crash, no NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "common/base/error.h"
#include "host/calib/calibrator.h"
#include "host/calib/synthetic_scene.h"
#include "tests/testing/test_support.h"

namespace lightcap::calib {
namespace {

SyntheticScene SmallScene(int cameras = 3, int views = 12) {
  SyntheticSceneOptions o;
  o.num_cameras = cameras;
  o.num_views = views;
  o.noise_sigma_px = 0.2;
  o.seed = testing::TestSeed();
  return MakeSyntheticScene(o);
}

std::string CalibrationError(const CalibrationData& data) {
  try {
    Calibrate(data);
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("unexpected exception: ") + e.what();
  }
  return "no error";
}

bool AllFinite(const CalibrationResult& r) {
  for (const auto& K : r.estimate.intrinsics) {
    for (double v : K) {
      if (!std::isfinite(v)) return false;
    }
  }
  for (const Rigid3d& T : r.estimate.T_world_cam) {
    if (!T.rotation.coeffs().allFinite() || !T.translation.allFinite()) return false;
  }
  return true;
}

TEST(DegenerateInput, CameraThatNeverSeesThePattern) {
  SyntheticScene scene = SmallScene();
  std::erase_if(scene.data.observations, [](const PatternObservation& o) { return o.camera == 1; });
  const std::string error = CalibrationError(scene.data);
  EXPECT_NE(error.find("camera 'cam_1' never sees the pattern"), std::string::npos) << error;
}

// Every view of cam_2 is seen by cam_2 alone: it cannot be placed relative to the others.
TEST(DegenerateInput, CameraWhoseViewsNoOtherCameraSees) {
  SyntheticScene scene = SmallScene(3, 40);
  std::set<int> views_of_2;
  for (const PatternObservation& o : scene.data.observations) {
    if (o.camera == 2) views_of_2.insert(o.view);
  }
  std::erase_if(scene.data.observations,
                [&](const PatternObservation& o) { return o.camera != 2 && views_of_2.count(o.view) > 0; });
  const std::string error = CalibrationError(scene.data);
  EXPECT_NE(error.find("camera 'cam_2' is not connected to the other cameras"), std::string::npos) << error;
  EXPECT_NE(error.find("is seen by another camera"), std::string::npos) << error;
}

// Two groups of cameras, each linked inside, none linking the groups: both groups are named.
TEST(DegenerateInput, CameraGroupsThatShareNoView) {
  SyntheticScene scene = SmallScene(4, 60);
  // Cameras 0, 1 keep the views they share with each other; 2, 3 drop every view that 0 or 1 see.
  std::set<int> views_of_01;
  for (const PatternObservation& o : scene.data.observations) {
    if (o.camera <= 1) views_of_01.insert(o.view);
  }
  std::erase_if(scene.data.observations,
                [&](const PatternObservation& o) { return o.camera >= 2 && views_of_01.count(o.view) > 0; });
  const std::string error = CalibrationError(scene.data);
  EXPECT_NE(error.find("groups that share no view"), std::string::npos) << error;
  EXPECT_NE(error.find("{'cam_0', 'cam_1'}"), std::string::npos) << error;
  EXPECT_NE(error.find("{'cam_2', 'cam_3'}"), std::string::npos) << error;
}

// A single view seen by one camera only is not an error: it still constrains that camera's intrinsics, and the
// result says so.
TEST(DegenerateInput, ViewSeenByOneCameraIsReported) {
  SyntheticScene scene = SmallScene();
  int single_view = -1;
  for (int v = 0; v < scene.data.NumViews() && single_view < 0; ++v) {
    int count = 0, first = -1;
    for (const PatternObservation& o : scene.data.observations) {
      if (o.view == v) {
        ++count;
        if (first < 0) first = o.camera;
      }
    }
    if (count >= 2 && v != 0) {
      single_view = v;
      std::erase_if(scene.data.observations,
                    [&](const PatternObservation& o) { return o.view == v && o.camera != first; });
    }
  }
  ASSERT_GE(single_view, 0);
  const CalibrationResult r = Calibrate(scene.data);
  EXPECT_TRUE(AllFinite(r));
  bool noted = false;
  for (const std::string& n : r.notes) noted = noted || n.find(scene.data.view_names[single_view]) != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(DegenerateInput, TooFewViews) {
  SyntheticScene scene = SmallScene(1, 12);
  // Keep two views of the one camera.
  int kept = 0;
  std::erase_if(scene.data.observations, [&](const PatternObservation&) { return ++kept > 2; });
  scene.data.world_reference.reset();
  const std::string error = CalibrationError(scene.data);
  EXPECT_NE(error.find("camera 'cam_0': 2 usable view(s) of the pattern, need at least 3"), std::string::npos) << error;
}

TEST(DegenerateInput, NoCamerasOrBrokenObservations) {
  EXPECT_NE(CalibrationError(CalibrationData{}).find("no cameras to calibrate"), std::string::npos);
  SyntheticScene scene = SmallScene();
  scene.data.observations[0].point_ids[0] = 10000;
  EXPECT_NE(CalibrationError(scene.data).find("point id 10000 out of range"), std::string::npos);
  scene = SmallScene();
  scene.data.observations[0].image_points[0].x() = std::nan("");
  EXPECT_NE(CalibrationError(scene.data).find("is not finite"), std::string::npos);
  scene = SmallScene();
  scene.data.observations.push_back(scene.data.observations[0]);
  EXPECT_NE(CalibrationError(scene.data).find("observed twice"), std::string::npos);
}

// Observations that do not belong to the pattern (random pixels for a view) do not produce NaN: the camera still
// calibrates (the points are rejected) or the call fails with a message; never a non-finite result.
TEST(DegenerateInput, GarbageObservationNeverGivesNaN) {
  SyntheticScene scene = SmallScene();
  std::mt19937_64 rng = testing::TestRng();
  std::uniform_real_distribution<double> u(0, 1);
  for (Eigen::Vector2d& p : scene.data.observations[3].image_points) p = Eigen::Vector2d(1920 * u(rng), 1080 * u(rng));
  try {
    const CalibrationResult r = Calibrate(scene.data);
    EXPECT_TRUE(AllFinite(r));
    EXPECT_FALSE(r.summary.rejected.empty());
  } catch (const InputError& e) {
    SUCCEED() << e.what();
  }
}

// One camera whose detector numbers the rows of the grid the other way (the asymmetric grid with an odd row count
// is symmetric about its middle row, so the reversed numbering is a valid grid seen from a proper pose): each camera
// is self-consistent, the cameras contradict each other, and the result says it is not usable, naming the camera.
TEST(DegenerateInput, ContradictoryPointOrderingIsNotUsable) {
  SyntheticScene scene = SmallScene(4, 20);
  const CalibrationPattern& pattern = SyntheticSceneOptions().pattern;
  for (PatternObservation& o : scene.data.observations) {
    if (o.camera != 3) continue;
    for (int& id : o.point_ids) id = (pattern.rows - 1 - id / pattern.cols) * pattern.cols + id % pattern.cols;
  }
  const CalibrationResult r = Calibrate(scene.data);
  EXPECT_TRUE(AllFinite(r));
  EXPECT_FALSE(r.usable);
  EXPECT_NE(r.problem.find("camera 'cam_3'"), std::string::npos) << r.problem;
}

}  // namespace
}  // namespace lightcap::calib
