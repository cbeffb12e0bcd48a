// Renders fisheye light-probe images in linear HDR: spherical lamp emitters of exact blob brightness over a dim
// environment (a gradient sky/floor or an equirectangular panorama).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "sim/render/sensor_noise.h"

namespace lightcap::sim {

// A spot lamp of the paper's model (DESIGN §2.5): at position_world, pointing along direction_world (unit),
// with intensity I(φ) = k1·φ² + k2 at the angle φ off its axis (k2 the peak, k1 < 0 for a fall-off), I = 0 past
// the cut-off half-angle φ0 = √(−k2/k1).
struct SpotLampModel {
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();   // L, metres
  Eigen::Vector3d direction_world = -Eigen::Vector3d::UnitZ();  // l, unit
  double k1 = 0.0;  // intensity units per rad²
  double k2 = 0.0;  // intensity units
};

// The blob brightness a probe sees (DESIGN §2.4–2.5):  B = I(φ)·C(θ)/‖P − L‖²  with
//   I(φ) = max(0, k1·φ² + k2), φ = ∠(l, P − L)  (the probe's direction from the lamp, off the lamp's axis),
//   C(θ) = α·θ² + 1, θ = ∠(z_cam, L − P)        (the lamp's zenith angle in the fisheye camera),
// P = T_world_cam.translation (the probe camera's centre), α the lens's radiometric coefficient (1/rad²).
// Units: B is in intensity units per m², the unit of a linear pixel sum in RenderProbeHdr.
double LampBlobBrightness(const SpotLampModel& lamp, const Rigid3d& T_world_cam, double alpha);
// The same formula from its terms: φ and θ in radians, distance in metres.
double LampBlobBrightness(double k1, double k2, double phi_rad, double theta_rad, double distance_m, double alpha);

// A lamp as the probe renders it: a uniform emitting sphere whose image (blob) sums to a given brightness.
struct LampEmitter {
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();  // L, metres
  double radius_m = 0.05;                                  // typically 0.05–0.1
  // B: the blob's sum of linear pixel values in each channel, times that channel's weight below, over the
  // whole footprint (including the part outside the image rectangle or the lens's image circle, which is
  // cut: then the visible sum is B·visible_fraction, see ProbeLampStats). With the default white weights each
  // of the B, G, R channels sums to B. Usually LampBlobBrightness(...).
  double brightness = 0.0;
  Eigen::Vector3d rgb_weight{1.0, 1.0, 1.0};  // R, G, B
};

// The dim surroundings (linear radiance, R G B, the image's units), a function of the world direction d of a
// pixel's ray (world Z up): elevation e = asin(d_z), azimuth a = atan2(d_y, d_x).
//   e ≥ 0: horizon_rgb + (zenith_rgb − horizon_rgb)·sin(e);   e < 0: floor_rgb (blended over 2° at e = 0),
// times (1 + wall_variation·cos(a)), a slow azimuthal brightness change. Choose about 1e-3 of a lamp's pixel
// radiance (ProbeLampStats::pixel_radiance) for a realistic contrast. All zero = black.
//
// Or, when `panorama` is set (CV_32FC3, BGR, linear, equirectangular, e.g. Poly Haven's .hdr read with
// ReadRadianceHdr), radiance = panorama_scale · bilinear lookup at
//   column c = (π − a)·W/(2π) − 0.5   (the centre column c = W/2 − 0.5 looks along world +X, azimuth 0; the
//                                      azimuth grows to the left, so +Y is at c = W/4 − 0.5; wraps around)
//   row    r = (π/2 − e)·H/π − 0.5   (row 0 the zenith +Z, the centre row the horizon, the last row the nadir)
// which is the view from inside the sphere with Z up (Poly Haven / Blender's convention up to the choice of
// which world axis the centre column faces: rotate T_world_cam to change it). The azimuths in
// shared/data/polyhaven_studio_hdr/SOURCE.txt grow to the right (with the column): they are −a here.
struct ProbeEnvironment {
  Eigen::Vector3d zenith_rgb = Eigen::Vector3d::Zero();
  Eigen::Vector3d horizon_rgb = Eigen::Vector3d::Zero();
  Eigen::Vector3d floor_rgb = Eigen::Vector3d::Zero();
  double wall_variation = 0.0;  // in [0, 1)
  const cv::Mat* panorama = nullptr;  // not owned; must outlive the call
  double panorama_scale = 1.0;
};

struct ProbeRenderOptions {
  // Edge pixels of a lamp's footprint are averaged over supersampling × supersampling samples, each through
  // the exact Unproject.
  int supersampling = 8;
  // The environment's bearings/radiance are evaluated every this many pixels and interpolated bilinearly
  // (gradient: radiance; panorama: bearings, then one lookup per pixel).
  int environment_step_px = 16;
  // The lens's image circle: pixels whose ray lies beyond this field angle θ (radians, from the optical axis)
  // are 0. 0 = the model's own limit (KannalaBrandt::MaxValidTheta, ≤ π).
  double max_field_angle_rad = 0.0;
};

// What was rendered for one lamp (for ground truth).
struct ProbeLampStats {
  bool in_view = false;       // some of its footprint lies in the image
  double coverage_px = 0;     // Σ coverage over the whole footprint, pixels (the footprint's area)
  double pixel_radiance = 0;  // k = brightness/coverage_px: the value of a fully covered pixel (× rgb_weight)
  double visible_fraction = 0;  // the part of coverage_px inside the image and the image circle
  // Coverage-weighted centroid of the footprint, pixels (includes the cut part); differs from the projection
  // of the centre by the fisheye's perspective/distortion bias (~1e-2 px for these sizes).
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // bounding box of the footprint, pixels, inclusive (may leave the image)
};

// Renders the probe image of a Kannala–Brandt camera at T_world_cam (maps camera → world) as CV_32FC3, channels
// B, G, R (OpenCV's order), linear radiance.
//   * Lamps: each LampEmitter is a sphere; a pixel's coverage c ∈ [0, 1] is the fraction of its samples whose
//     ray (exact Unproject, valid past 90° off-axis) hits the sphere — the exact silhouette, supersampled on
//     edge pixels. The pixel gets c·k·rgb_weight with k = brightness/Σc over the footprint, so the blob sums to
//     `brightness` per channel exactly (up to float rounding, ~1e-7). The lamp occludes the environment behind
//     it: the environment is scaled by (1 − c) there. Overlapping lamps add (occlusion between lamps is not
//     modelled).
//   * Environment: see ProbeEnvironment; pixels beyond the image circle (options.max_field_angle_rad) are 0.
//   * Noise: SensorNoise in linear radiance units (σ² = read_sigma² + shot_gain·value), added inside the image
//     circle; values may go negative (unbiased; .hdr cannot store them, .exr can).
// Deterministic for a seed. Throws std::invalid_argument when the camera is not a valid kannala_brandt camera or
// an option is out of range. `stats`, when given, receives one entry per lamp.
cv::Mat RenderProbeHdr(const CameraIntrinsics& fisheye, const Rigid3d& T_world_cam, const std::vector<LampEmitter>& lamps,
                       const ProbeEnvironment& environment, const SensorNoise& noise, uint64_t seed,
                       const ProbeRenderOptions& options = {}, std::vector<ProbeLampStats>* stats = nullptr);
// The same into *image, whose buffer is reused when it already has the size and type (a 24 MP probe is 288 MB:
// allocating and first-touching it costs more than rendering into it; see docs/performance.md).
void RenderProbeHdr(const CameraIntrinsics& fisheye, const Rigid3d& T_world_cam, const std::vector<LampEmitter>& lamps,
                    const ProbeEnvironment& environment, const SensorNoise& noise, uint64_t seed,
                    const ProbeRenderOptions& options, std::vector<ProbeLampStats>* stats, cv::Mat* image);

// The fisheye view of an equirectangular HDR panorama (CV_32FC3, BGR, linear; axes as ProbeEnvironment states),
// no lamps: RenderProbeHdr with environment.panorama = &equirect.
cv::Mat RenderProbeFromPanorama(const CameraIntrinsics& fisheye, const Rigid3d& T_world_cam, const cv::Mat& equirect,
                                double scale = 1.0, const SensorNoise& noise = {}, uint64_t seed = 0,
                                const ProbeRenderOptions& options = {});

// World direction (unit, Z up) → panorama pixel position (column, row) of the convention above, and back.
Eigen::Vector2d PanoramaPixelOfDirection(const Eigen::Vector3d& d_world, int width, int height);
Eigen::Vector3d DirectionOfPanoramaPixel(double column, double row, int width, int height);

}  // namespace lightcap::sim
