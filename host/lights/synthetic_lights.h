// A synthetic light-probe scene shared by the tests and the bench (COLMAP's synthetic-scene idea): fisheye probes
// looking up over a floor area, spot lamps above it, and the blobs they make with the measurement model of
// DESIGN §2.4–2.5, B = I(φ)·C(θ)/‖P − L‖², with centroid and brightness noise and optionally noisy probe poses.
// Independent of sim/ (the simulator writes sessions; this stays in memory and takes any lamp profile).
//
//   SyntheticSceneOptions o;
//   o.num_lamps = 50; o.num_probes = 200;
//   const SyntheticLightScene s = MakeSyntheticLightScene(o);
//   EstimateLights(s.camera, s.views, s.blobs, s.alpha, {});
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <numbers>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/session/probe_files.h"
#include "host/lights/probe_rays.h"

namespace lightcap::lights {

struct SyntheticLamp {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();  // unit
  double k1 = -1.0, k2 = 1.0;                             // I(φ) = k1·φ² + k2, 0 beyond the cut-off
  // Another profile I(φ) (φ in radians) for lamps outside the model; empty: k1·φ² + k2.
  std::function<double(double)> profile;
  double Intensity(double phi_rad) const;
  double BeamAngleRad() const { return 2.0 * std::sqrt(-k2 / (2.0 * k1)); }
};

struct SyntheticSceneOptions {
  int num_lamps = 4;
  int num_probes = 30;
  Eigen::Vector2d area_min_m{-2.5, -2.0}, area_max_m{2.5, 2.0};  // probe positions (x, y), a near-square grid
  Eigen::Vector2d probe_height_m{1.0, 1.8};
  double max_tilt_deg = 10.0;
  Eigen::Vector2d lamp_height_m{2.6, 4.5};
  Eigen::Vector2d beam_angle_deg{30.0, 70.0};
  Eigen::Vector2d peak_intensity{500.0, 3000.0};
  double alpha = -0.05;  // C(θ) = αθ² + 1
  double centroid_sigma_px = 0.1;
  double brightness_sigma_rel = 0.01;
  double pose_rotation_sigma_rad = 0.0;  // per axis; the views then carry this covariance and noisy poses
  double pose_translation_sigma_m = 0.0;
  double max_field_angle_rad = 95.0 * std::numbers::pi / 180.0;  // the lens's image circle
  double saturation_brightness = 0.0;                            // > 0: a blob with B above it is saturated
  uint64_t seed = 1;
};

struct SyntheticLightScene {
  CameraIntrinsics camera;  // the default studio's probe fisheye (6000×4000 Kannala–Brandt)
  double alpha = 0.0;
  std::vector<SyntheticLamp> lamps;
  std::vector<Rigid3d> true_poses;  // T_world_cam per probe
  std::vector<ProbeView> views;     // what the estimator gets (noisy when pose σ > 0)
  session::ProbeBlobs blobs;
  std::vector<std::vector<int>> blob_lamp;  // per probe, the lamp of each blob (blobs' order)
};

// The default studio's probe camera.
CameraIntrinsics SyntheticProbeCamera();

// Lamps on a grid above the area (enlarged by 1 m), each aimed at a random point of the area at 0.5–1.2 m.
SyntheticLightScene MakeSyntheticLightScene(const SyntheticSceneOptions& options);

// The blobs of `lamps` in probes at `true_poses` (noise from options, seeded by options.seed); fills blobs, blob_lamp,
// and the views (exact, or noisy with covariance when the options' pose σs are > 0).
void ObserveSyntheticLamps(const SyntheticSceneOptions& options, SyntheticLightScene* scene);

}  // namespace lightcap::lights
