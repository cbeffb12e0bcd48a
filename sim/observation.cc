// Noise-free observations of pattern points, markers and lamps through common/camera's models.
#include "sim/observation.h"

#include <cmath>
#include <numbers>

#include "common/camera/camera_model.h"
#include "common/camera/sphere_image.h"

namespace lightcap::sim {
namespace {

bool InsideImage(const CameraIntrinsics& camera, const Eigen::Vector2d& uv, double margin_px) {
  // The image spans [−0.5, size − 0.5] in OpenCV pixel coordinates.
  return uv.x() - margin_px >= -0.5 && uv.y() - margin_px >= -0.5 && uv.x() + margin_px <= camera.width - 0.5 &&
         uv.y() + margin_px <= camera.height - 0.5;
}

}  // namespace

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

std::optional<std::vector<Eigen::Vector2d>> ObservePattern(const CameraIntrinsics& camera, const Rigid3d& T_world_cam,
                                                           const CalibrationPattern& pattern,
                                                           const Rigid3d& T_world_pattern, double max_view_angle_rad) {
  const Rigid3d T_cam_world = T_world_cam.Inverse();
  const Eigen::Vector3d normal_world = T_world_pattern.rotation * CalibrationPattern::PrintedFaceNormal();
  const double cos_max = std::cos(max_view_angle_rad);
  const double feature_m =
      pattern.kind == PatternKind::kAsymmetricCircles ? pattern.circle_diameter_m : pattern.spacing_m;
  const double fx = camera.params[0];
  std::vector<Eigen::Vector2d> points;
  for (const Eigen::Vector3d& p_pattern : pattern.ObjectPoints()) {
    const Eigen::Vector3d p_world = T_world_pattern * p_pattern;
    const Eigen::Vector3d to_camera = T_world_cam.translation - p_world;
    const double distance = to_camera.norm();
    if (!(normal_world.dot(to_camera) >= cos_max * distance)) return std::nullopt;
    const Eigen::Vector3d p_cam = T_cam_world * p_world;
    if (!(p_cam.z() > 0.0)) return std::nullopt;
    const std::optional<Eigen::Vector2d> uv = Project(camera, p_cam);
    if (!uv) return std::nullopt;
    const double feature_px = fx * feature_m / p_cam.z();
    if (feature_px < kMinPatternFeaturePx || !InsideImage(camera, *uv, 0.5 * feature_px + 1.0)) return std::nullopt;
    points.push_back(*uv);
  }
  return points;
}

std::optional<MarkerObservation> ObserveMarker(const CameraIntrinsics& camera, const Rigid3d& T_world_cam,
                                               const Eigen::Vector3d& p_world, double diameter_m) {
  const Eigen::Vector3d p_cam = T_world_cam.Inverse() * p_world;
  if (!(p_cam.z() > 0.5 * diameter_m)) return std::nullopt;
  const std::optional<Eigen::Vector2d> uv = Project(camera, p_cam);
  if (!uv) return std::nullopt;
  const double radius_px = camera.params[0] * 0.5 * diameter_m / p_cam.z();
  if (!InsideImage(camera, *uv, radius_px)) return std::nullopt;
  // 128 outline points: the polygon's centroid is off the curve's by O(1/n²) of the radius, ~2e-5 px for a 20 px
  // marker (tests/common/camera/sphere_image_test.cc), far below any detector's σ.
  const std::optional<SphereImage> image = ProjectSphere(camera, p_cam, 0.5 * diameter_m, 128);
  if (!image) return std::nullopt;
  return MarkerObservation{*uv, image->centroid_px, std::numbers::pi * radius_px * radius_px};
}

double LampBrightness(const Rigid3d& T_world_probe, const session::TruthLamp& lamp, double radiometric_alpha,
                      double* theta_rad, double* phi_rad, double* distance_m) {
  const Eigen::Vector3d from_lamp = T_world_probe.translation - lamp.position_m;  // P − L
  const double distance = from_lamp.norm();
  const double phi = AngleBetween(lamp.direction, from_lamp);
  const Eigen::Vector3d p_cam = T_world_probe.Inverse() * lamp.position_m;
  const double theta = std::atan2(p_cam.head<2>().norm(), p_cam.z());
  if (theta_rad != nullptr) *theta_rad = theta;
  if (phi_rad != nullptr) *phi_rad = phi;
  if (distance_m != nullptr) *distance_m = distance;
  const double intensity = lamp.Intensity(phi);
  if (!(intensity > 0.0)) return 0.0;
  return intensity * (radiometric_alpha * theta * theta + 1.0) / (distance * distance);
}

std::optional<LampObservation> ObserveLamp(const CameraIntrinsics& fisheye, const Rigid3d& T_world_probe,
                                           const session::TruthLamp& lamp, double radiometric_alpha,
                                           double max_field_angle_rad) {
  LampObservation obs;
  obs.brightness =
      LampBrightness(T_world_probe, lamp, radiometric_alpha, &obs.theta_rad, &obs.phi_rad, &obs.distance_m);
  if (!(obs.brightness > 0.0) || !(obs.distance_m > lamp.radius_m)) return std::nullopt;
  if (obs.theta_rad > max_field_angle_rad) return std::nullopt;
  const Eigen::Vector3d p_cam = T_world_probe.Inverse() * lamp.position_m;
  const std::optional<Eigen::Vector2d> uv = Project(fisheye, p_cam);
  if (!uv || !InsideImage(fisheye, *uv, 0.0)) return std::nullopt;
  obs.centre_px = *uv;
  // Local magnification of the Kannala–Brandt mapping r = f·θd(θ): radial f·dθd/dθ, tangential f·θd/sin θ
  // (→ f on the axis). A small disc of angular radius ρ images to an ellipse of area π·ρ²·(radial·tangential).
  const double* k = fisheye.params.data();
  const double theta = obs.theta_rad;
  const double theta2 = theta * theta;
  const double theta_d = theta * (1.0 + theta2 * (k[4] + theta2 * (k[5] + theta2 * (k[6] + theta2 * k[7]))));
  const double slope =
      1.0 + theta2 * (3.0 * k[4] + theta2 * (5.0 * k[5] + theta2 * (7.0 * k[6] + theta2 * 9.0 * k[7])));
  const double tangential = theta > 1e-6 ? theta_d / std::sin(theta) : 1.0;
  const double rho = std::asin(lamp.radius_m / obs.distance_m);
  obs.area_px = std::numbers::pi * rho * rho * k[0] * k[1] * slope * tangential;
  return obs;
}

}  // namespace lightcap::sim
