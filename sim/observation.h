// The simulator's noise-free measurement model: what a camera sees of the pattern, a marker, a lamp.
//
// GenerateStudio uses it to decide visibility (truth seen_by lists), SimulateFeatures to make the measurements
// before noise. Every projection goes through common/camera's Project (one std::visit), so the simulator is
// exact about the models. Frames: T_world_cam maps camera → world (DESIGN §3); pixels are OpenCV's.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "common/geometry/rigid3.h"
#include "common/session/truth.h"
#include "common/studio/studio.h"

namespace lightcap::sim {

// Smallest projected circle (or chessboard square) a detector is assumed to find, pixels.
inline constexpr double kMinPatternFeaturePx = 4.0;

// The pixels of every pattern point (object-point order) when the camera sees the whole pattern: each point in
// front of the camera, projecting inside the image at least one projected circle radius plus one pixel from the
// edge, the board's printed face (+z side) turned towards the camera by at most max_view_angle_rad at every
// point, and circles (chessboard: squares) at least kMinPatternFeaturePx wide. nullopt otherwise.
std::optional<std::vector<Eigen::Vector2d>> ObservePattern(const CameraIntrinsics& camera, const Rigid3d& T_world_cam,
                                                           const CalibrationPattern& pattern,
                                                           const Rigid3d& T_world_pattern, double max_view_angle_rad);

// A marker sphere (centre p_world, diameter_m) in a camera: the projection of its centre, the area centroid of its
// silhouette (what a marker detector measures, common/camera/sphere_image.h: outwards of the centre by up to
// ~0.2 px near the image's edge for 4 cm markers at 1–2 m) and the area of its image approximated as a disc of
// radius fx·(diameter/2)/depth (pixels²). nullopt when the centre or the silhouette does not project, or the disc
// does not fit inside the image.
struct MarkerObservation {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  double area_px = 0.0;
};
std::optional<MarkerObservation> ObserveMarker(const CameraIntrinsics& camera, const Rigid3d& T_world_cam,
                                               const Eigen::Vector3d& p_world, double diameter_m);

// A lamp in the fisheye probe camera (DESIGN §2.4–2.5): B = I(φ)·C(θ)/‖P − L‖², C(θ) = α·θ² + 1.
struct LampObservation {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  // projection of L
  double brightness = 0.0;                              // B, linear (sum over the blob)
  double area_px = 0.0;     // image of the emitting disc: π·ρ²·fx·fy·(dθd/dθ)·(θd/sin θ), ρ = asin(r/d)
  double theta_rad = 0.0;   // zenith angle of L in the probe camera, atan2(ρ, z)
  double phi_rad = 0.0;     // ∠(lamp direction, P − L)
  double distance_m = 0.0;  // ‖P − L‖
};
// B of `lamp` in a probe camera at T_world_probe with its terms; 0 when I(φ) = 0 (outside the beam).
// θ = atan2(ρ, z) of L in the camera frame (valid past 90°), φ = ∠(direction, P − L), distance = ‖P − L‖.
double LampBrightness(const Rigid3d& T_world_probe, const session::TruthLamp& lamp, double radiometric_alpha,
                      double* theta_rad = nullptr, double* phi_rad = nullptr, double* distance_m = nullptr);

// nullopt when I(φ) = 0 (outside the beam), θ > max_field_angle_rad (outside the lens's image circle), or L
// does not project inside the image. T_world_probe maps probe camera → world; P is its translation.
std::optional<LampObservation> ObserveLamp(const CameraIntrinsics& fisheye, const Rigid3d& T_world_probe,
                                           const session::TruthLamp& lamp, double radiometric_alpha,
                                           double max_field_angle_rad);

// The angle between two non-zero vectors, atan2(|a × b|, a·b): accurate at 0 and π (radians).
double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace lightcap::sim
