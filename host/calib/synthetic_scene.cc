// Synthetic calibration scenes: a ring of cameras, random pattern poses facing them, seeded Gaussian pixel noise.
#include "host/calib/synthetic_scene.h"

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <variant>

namespace lightcap::calib {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMarginPx = 8.0;             // points this close to the image border are not detected
constexpr double kMaxViewingAngleRad = 1.22;  // 70°: more oblique boards are not detected

Eigen::Matrix3d LookAt(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d z = (to - from).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return R;
}

std::vector<double> Intrinsics(const CalibrationModel& model, const SyntheticSceneOptions& o, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double fx = o.focal_px * (1.0 + 0.05 * u(rng));
  const double fy = fx * (1.0 + 0.002 * u(rng));
  const double cx = 0.5 * o.width + 15.0 * u(rng);
  const double cy = 0.5 * o.height + 10.0 * u(rng);
  if (std::holds_alternative<KannalaBrandt>(model)) {
    return {fx, fy, cx, cy, 0.02 + 0.01 * u(rng), -0.005, 0.001, -0.0002};
  }
  std::vector<double> p = {fx,
                           fy,
                           cx,
                           cy,
                           -0.20 + 0.05 * u(rng),
                           0.05 + 0.02 * u(rng),
                           2e-4 * u(rng),
                           2e-4 * u(rng),
                           -0.01 * (1.0 + 0.5 * u(rng))};
  if (std::holds_alternative<PinholeRational>(model)) p.insert(p.end(), {0.01 * u(rng), 0.0, 0.0});
  return p;
}

}  // namespace

SyntheticScene MakeSyntheticScene(const SyntheticSceneOptions& o) {
  if (o.num_cameras < 1 || o.num_views < 1 || o.width < 1 || o.height < 1 || !(o.focal_px > 0) ||
      !(o.noise_sigma_px >= 0)) {
    throw std::invalid_argument("MakeSyntheticScene: cameras, views, image size and focal must be positive");
  }
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  SyntheticScene scene;
  CalibrationData& data = scene.data;
  data.object_points = o.pattern.ObjectPoints();
  const Eigen::Vector3d pattern_centre((2 * o.pattern.cols - 1) * o.pattern.spacing_m / 2,
                                       (o.pattern.rows - 1) * o.pattern.spacing_m / 2, 0);

  for (int c = 0; c < o.num_cameras; ++c) {
    const double azimuth = 2 * kPi * c / o.num_cameras + 0.1 * u(rng);
    const Eigen::Vector3d position(o.ring_radius_m * std::cos(azimuth), o.ring_radius_m * std::sin(azimuth),
                                   o.camera_height_m + 0.2 * u(rng));
    const Eigen::Vector3d target(0.3 * u(rng), 0.3 * u(rng), 0.9 + 0.2 * u(rng));
    scene.truth.T_world_cam.emplace_back(Eigen::Quaterniond(LookAt(position, target)), position);
    scene.truth.intrinsics.push_back(Intrinsics(o.model, o, rng));
    data.cameras.push_back({"cam_" + std::to_string(c), CameraRole::kWitness, o.model, o.width, o.height});
  }

  const int first_random = o.floor_view ? 1 : 0;
  for (int v = 0; v < o.num_views + first_random; ++v) {
    if (v < first_random) {
      scene.truth.T_world_pattern.push_back(CalibrationPattern::FloorViewPose());
      data.view_names.push_back("floor");
      continue;
    }
    // The visible face (normal −z of the pattern frame) tilted 20°–70° from vertical towards a random azimuth.
    const double tilt = (45.0 + 25.0 * u(rng)) * kPi / 180.0, azimuth = kPi * u(rng);
    const Eigen::Vector3d normal(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                                 std::cos(tilt));
    const Eigen::Vector3d z = -normal;
    const Eigen::Vector3d any = std::abs(z.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d x0 = any.cross(z).normalized();
    const double spin = kPi * u(rng);
    const Eigen::Vector3d x = std::cos(spin) * x0 + std::sin(spin) * z.cross(x0);
    Eigen::Matrix3d R;
    R << x, z.cross(x), z;
    const Eigen::Vector3d centre(0.8 * u(rng), 0.8 * u(rng), 1.05 + 0.55 * u(rng));
    scene.truth.T_world_pattern.push_back(Rigid3d(Eigen::Quaterniond(R), centre - R * pattern_centre));
    data.view_names.push_back("view_" + std::to_string(v));
  }

  for (int v = 0; v < data.NumViews(); ++v) {
    const Rigid3d& T_world_pattern = *scene.truth.T_world_pattern[v];
    const Eigen::Vector3d normal = -(T_world_pattern.rotation * Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d centre_world = T_world_pattern * pattern_centre;
    for (int c = 0; c < o.num_cameras; ++c) {
      const Rigid3d T_cam_world = scene.truth.T_world_cam[c].Inverse();
      const Eigen::Vector3d to_camera = (scene.truth.T_world_cam[c].translation - centre_world).normalized();
      if (normal.dot(to_camera) < std::cos(kMaxViewingAngleRad)) continue;
      PatternObservation obs;
      obs.camera = c;
      obs.view = v;
      obs.sigma_px = o.noise_sigma_px > 0 ? o.noise_sigma_px : 0.2;
      for (int i = 0; i < static_cast<int>(data.object_points.size()); ++i) {
        Eigen::Vector2d uv;
        if (!ProjectPoint(o.model, scene.truth.intrinsics[c].data(),
                          T_cam_world * (T_world_pattern * data.object_points[i]), &uv)) {
          continue;
        }
        if (uv.x() < kMarginPx || uv.y() < kMarginPx || uv.x() > o.width - 1 - kMarginPx ||
            uv.y() > o.height - 1 - kMarginPx) {
          continue;
        }
        obs.image_points.push_back(uv + o.noise_sigma_px * Eigen::Vector2d(noise(rng), noise(rng)));
        obs.point_ids.push_back(i);
      }
      if (static_cast<int>(obs.point_ids.size()) >= o.min_points_per_observation)
        data.observations.push_back(std::move(obs));
    }
  }
  if (o.floor_view) {
    bool seen = false;
    for (const PatternObservation& obs : data.observations) seen = seen || obs.view == 0;
    if (seen) data.world_reference = WorldReference{0, CalibrationPattern::FloorViewPose()};
  }
  return scene;
}

}  // namespace lightcap::calib
