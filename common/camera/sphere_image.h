// The image of a sphere through a camera model: its silhouette's area centroid beside the projection of its centre.
//
// A marker detector measures the centroid of a sphere's silhouette (the image of its tangent cone), which is not
// the image of the sphere's centre: under perspective the silhouette is an ellipse-like region whose centroid lies
// outwards of the projected centre by ≈ f·α²·tanθ·(1 + tan²θ) (α the sphere's angular radius, θ its field angle),
// and distortion moves it further. Registration and hand-eye (host/register) predict a marker's measured centroid
// with it; the simulator's tests take it as the truth of a rendered marker.
//
//   const std::optional<SphereImage> s = ProjectSphere(camera, c_cam, 0.5 * marker.diameter_m);
//   if (s) predicted_centroid = s->centroid_px;  // s->centre_px is Project(camera, c_cam)
#pragma once

#include <Eigen/Core>
#include <optional>

#include "common/camera/camera_model.h"

namespace lightcap {

struct SphereImage {
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();  // area centroid of the silhouette (pixels, wire.md's convention)
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();    // the projection of the sphere's centre
  double area_px = 0.0;                                   // the silhouette's area, pixels²
};

// The silhouette of the sphere of centre c_cam (camera frame, metres) and radius_m: the tangent cone's boundary
// circle through the camera's forward model, `points` points (≥ 16), and its shoelace area centroid. The polygon's
// centroid differs from the curve's by O(1/points²) of the radius (measured: 6e-6 px at 512 points, 2e-5 px at
// 128, for ~20 px markers far off the axis).
// nullopt when the camera is inside the sphere, a boundary point or the centre does not project, or the outline
// is degenerate.
std::optional<SphereImage> ProjectSphere(const CameraIntrinsics& camera, const Eigen::Vector3d& c_cam, double radius_m,
                                         int points = 512);

}  // namespace lightcap
