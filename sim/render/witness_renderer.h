// Renders a witness camera's frame: the circle-grid board, the rig's shaded marker spheres, background, noise.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/studio/studio.h"
#include "sim/render/pixel_ray_map.h"
#include "sim/render/sensor_noise.h"

namespace lightcap::sim {

// The calibration board: a flat white board of uniform radiance with the pattern printed on it.
//  * Asymmetric circles: black filled discs of pattern.circle_diameter_m centred on pattern.ObjectPoints().
//  * Chessboard: black and white squares of pattern.spacing_m whose inner corners are the ObjectPoints().
// The board is the rectangle (pattern frame, z = 0) spanning the printed marks plus board_margin_m on every
// side. The print is on the board's −z face (CalibrationPattern::PrintedFaceNormal, OpenCV's convention: a camera
// that sees the print sees the pattern frame's z axis pointing away from it); from behind, the board is blank.
struct PatternView {
  CalibrationPattern pattern;
  Rigid3d T_world_pattern;  // maps pattern-frame points (studio.h: origin at point 0, z = 0 plane) to world
  double board_margin_m = 0.04;
  // Linear radiance of the white board and of the black print, per channel R, G, B (1 = the output's white).
  // Uniform over the board, so circle centroids are not biased by shading.
  Eigen::Vector3d board_rgb_linear{0.80, 0.80, 0.80};
  Eigen::Vector3d print_rgb_linear{0.03, 0.03, 0.03};
};

// One rig marker: a sphere of diameter_m centred at center_world, of colour rgb_linear (linear RGB in [0, 1],
// e.g. MarkerColorClass::rgb_linear), shaded Lambert + ambient under the scene's light.
struct MarkerView {
  Eigen::Vector3d center_world = Eigen::Vector3d::Zero();  // metres
  double diameter_m = 0.04;
  Eigen::Vector3d rgb_linear{0.8, 0.05, 0.04};
};

// The plausible background behind everything: a vertical grey gradient times a smooth value-noise texture,
// a function of the pixel position only (it stands for far walls, out of focus). Linear radiance.
struct WitnessBackground {
  double level = 0.16;             // mean linear grey
  double gradient = 0.5;           // relative change from the top row (1 − gradient/2) to the bottom (1 + gradient/2)
  double texture = 0.3;            // relative amplitude of the texture, in [0, 1)
  double texture_scale_px = 40.0;  // feature size of the texture's finest octave (pixels)
  uint64_t texture_seed = 1;
};

// What a witness camera sees, in world coordinates (metres).
struct WitnessSceneView {
  std::optional<PatternView> pattern;
  std::vector<MarkerView> markers;
  WitnessBackground background;
  // Marker shading: radiance = rgb_linear·(ambient + diffuse·max(0, n·l)), l the unit direction towards the
  // light (world frame), n the sphere's outward normal at the hit.
  Eigen::Vector3d light_direction_world{0.3, -0.2, 1.0};  // normalised by the renderer
  double ambient = 0.35;
  double diffuse = 0.65;
};

// How the frame is rendered and encoded.
struct WitnessRenderOptions {
  // Edge pixels (crossed by a circle, board or sphere outline, or with a corner outside the model's domain)
  // are averaged over supersampling × supersampling samples; the others take one sample at their centre.
  int supersampling = 8;
  // Rendered circle centroids match the exact projected regions to ≤ 0.007 px at 8 (≤ 0.004 px at 16; the error
  // falls as 1/n), measured in linear intensity.
  // false: sample bearings are bilinear in the pixel's corner bearings from the PixelRayMap (≤ 2e-4 px off
  // the exact inverse, see pixel_ray_map.h). true: every corner and sample goes through Unproject (~20× slower,
  // for validating the fast path).
  bool exact_unproject = false;
  // Output encoding of the 8-bit frame: sRGB (IEC 61966-2-1) as a camera's ISP delivers it, or linear
  // (DN = 255·radiance) for tests that need linear pixel values. Warning for detectors: an intensity-weighted
  // centroid taken on the sRGB-encoded DN weights edge pixels non-linearly in their coverage, which moves circle
  // centroids by up to ~0.04 px (measured, 30 mm circles at 14 px radius); decode to linear first (SrgbDecode).
  bool srgb_output = true;
};

// Renders the frame of a camera at T_world_cam (maps camera → world, DESIGN §3) as CV_8UC3 BGR of
// camera.width × camera.height, with an exact inverse mapping: each sample's bearing comes from the camera's
// inverse model (distortion included) and is intersected with the board plane (point-in-disc / square test)
// and with every marker sphere (ray–sphere test); the nearest hit wins, else the background. Only pixels in the
// projected bounding boxes of the board and the spheres are traced; edge pixels are supersampled (see
// WitnessRenderOptions), so the anti-aliased outlines are the exact images of the discs and spheres.
//
// Pixel values: linear radiance → encoding (sRGB by default) → 8-bit DN, then sensor noise in DN of the
// delivered frame (SensorNoise: σ² = read_sigma² + shot_gain·DN), rounded and clamped to [0, 255].
// Deterministic: the same inputs and seed give identical bytes. Throws std::invalid_argument for invalid
// intrinsics, a ray map built for other intrinsics, or supersampling < 1.
//
//   const PixelRayMap map = PixelRayMap::Build(camera);  // once per camera
//   WitnessSceneView scene;
//   scene.pattern = PatternView{studio.pattern, T_world_pattern};
//   scene.markers.push_back({p_world, 0.04, {0.8, 0.05, 0.04}});
//   cv::Mat bgr = RenderWitnessFrame(map, T_world_cam, scene, SensorNoise{1.5, 0.0}, seed);
cv::Mat RenderWitnessFrame(const PixelRayMap& ray_map, const Rigid3d& T_world_cam, const WitnessSceneView& scene,
                           const SensorNoise& noise, uint64_t seed, const WitnessRenderOptions& options = {});

// The same with the ray map taken from CachedPixelRayMap(camera) (built on first use, ~0.1–0.3 s).
cv::Mat RenderWitnessFrame(const CameraIntrinsics& camera, const Rigid3d& T_world_cam, const WitnessSceneView& scene,
                           const SensorNoise& noise, uint64_t seed, const WitnessRenderOptions& options = {});

}  // namespace lightcap::sim
