// A sphere's silhouette centroid through a camera model (common/camera/sphere_image.h).
#include "common/camera/sphere_image.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace lightcap {

std::optional<SphereImage> ProjectSphere(const CameraIntrinsics& camera, const Eigen::Vector3d& c_cam, double radius_m,
                                         int points) {
  const double dist = c_cam.norm();
  if (!(radius_m > 0) || !(dist > radius_m) || points < 16) return std::nullopt;
  const std::optional<Eigen::Vector2d> centre = Project(camera, c_cam);
  if (!centre) return std::nullopt;
  const double alpha = std::asin(radius_m / dist);
  const Eigen::Vector3d axis = c_cam / dist, e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  // Shoelace over the outline, relative to the projected centre (keeps the sums small and exact to rounding).
  double a2 = 0, cx = 0, cy = 0;
  Eigen::Vector2d first = Eigen::Vector2d::Zero(), prev = Eigen::Vector2d::Zero();
  for (int k = 0; k <= points; ++k) {
    Eigen::Vector2d p;
    if (k < points) {
      const double phi = 2.0 * std::numbers::pi * k / points;
      const std::optional<Eigen::Vector2d> uv =
          Project(camera, ca * axis + sa * (std::cos(phi) * e1 + std::sin(phi) * e2));
      if (!uv) return std::nullopt;
      p = *uv - *centre;
      if (k == 0) first = p;
    } else {
      p = first;
    }
    if (k > 0) {
      const double cross = prev.x() * p.y() - p.x() * prev.y();
      a2 += cross, cx += (prev.x() + p.x()) * cross, cy += (prev.y() + p.y()) * cross;
    }
    prev = p;
  }
  if (!(std::abs(a2) > 1e-12) || !std::isfinite(a2)) return std::nullopt;
  SphereImage out;
  out.centre_px = *centre;
  out.centroid_px = *centre + Eigen::Vector2d(cx, cy) / (3.0 * a2);
  out.area_px = 0.5 * std::abs(a2);
  return out;
}

}  // namespace lightcap
