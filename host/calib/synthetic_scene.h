// Synthetic multi-camera calibration scenes with known truth, shared by tests and benchmarks (COLMAP style).
//
// A studio-like ring of witness cameras at about the same height looks at the set; the asymmetric circle grid is
// held in `num_views` random poses in the middle of the set, tilted towards the cameras, plus (view 0) lying on the
// floor at the world origin as the world reference. Each camera observes the points of a view that project inside
// its image (partial boards included, when at least min_points_per_observation do) and face it, with Gaussian noise
// of noise_sigma_px per coordinate. Everything is drawn from one seeded generator: same options → same scene.
//
//   SyntheticSceneOptions o;
//   o.num_cameras = 6;
//   o.seed = 7;
//   SyntheticScene scene = MakeSyntheticScene(o);
//   CalibrationResult r = Calibrate(scene.data);   // compare r.estimate with scene.truth
#pragma once

#include <cstdint>

#include "common/studio/studio.h"
#include "host/calib/calibration_data.h"

namespace lightcap::calib {

struct SyntheticSceneOptions {
  int num_cameras = 6;
  int num_views = 30;  // random poses, plus the floor view 0
  CalibrationPattern pattern{PatternKind::kAsymmetricCircles, 11, 8, 0.04, 0.02};
  int width = 1920;
  int height = 1080;
  double focal_px = 1400;      // mean; each camera ±5 %
  double ring_radius_m = 3.0;  // camera distance from the set's vertical axis
  double camera_height_m = 2.5;
  double noise_sigma_px = 0.2;  // per image coordinate; 0 = exact projections
  int min_points_per_observation = 20;
  bool floor_view = true;  // view 0 on the floor, the world reference
  CalibrationModel model = PinholeBrownConrady{};
  std::uint64_t seed = 1;
};

struct SyntheticScene {
  CalibrationData data;       // observations with noise; world_reference set when floor_view
  CalibrationEstimate truth;  // intrinsics, T_world_cam, T_world_pattern used to project
};

// The scene described above. Throws std::invalid_argument for options that cannot give a scene (no camera, no
// view, a non-positive size or focal).
SyntheticScene MakeSyntheticScene(const SyntheticSceneOptions& options);

}  // namespace lightcap::calib
