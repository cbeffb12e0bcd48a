// PixelRayMap: the exact bearings of a camera's pixel-corner grid, computed once per camera and interpolated.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <vector>

#include "common/camera/camera_model.h"

namespace lightcap::sim {

// The inverse mapping of a camera (pixel → unit bearing in the camera frame, distortion included), tabulated
// once so that renderers never run the iterative Unproject per pixel.
//
// Nodes lie on the pixel corners: node (i, j) is the pixel position (i·step − 0.5, j·step − 0.5) (OpenCV pixel
// coordinates: (0, 0) is the centre of the top-left pixel), i = 0 … ⌈width/step⌉, j = 0 … ⌈height/step⌉, so the
// nodes cover the whole image. Each node holds Unproject(node) (common/camera), converged to 1e-10 px, stored as
// 3 floats; a node outside the model's domain holds NaN.
//
// Accuracy of Bearing() (interpolated, renormalised) against the exact Unproject, as a reprojection error:
// float storage (~6e-8 rad, 1e-4 px at f ≈ 1400 px) plus the bilinear error h²/8·|∂²b/∂u²|. Measured on
// OpenCV-like Brown–Conrady lenses (k1 = −0.08 and −0.28; tests/sim/render asserts the bounds): ≤ 1.3e-4 px at
// step 1, ≤ 3.2e-4 px at step 2 — bounds 2e-4 px and 5e-4 px, > 40× below the 0.02 px of issue 3's centroid
// criterion.
//
// Memory: 12 bytes per node, 25 MB for a 1920×1080 camera at step 1 (6.3 MB at step 2).
class PixelRayMap {
 public:
  // Unprojects every node (in parallel with cv::parallel_for_). step_px ≥ 1. Throws std::invalid_argument when
  // the intrinsics fail ValidateIntrinsics (the message says why) or step_px < 1.
  static PixelRayMap Build(const CameraIntrinsics& camera, int step_px = 1);

  // Bilinear interpolation of the four nodes around pixel position (u, v), renormalised to a unit bearing.
  // Returns false (and sets *bearing to NaN) when one of them lies outside the model's domain. Positions up to
  // one step outside the node grid are extrapolated from the border cell.
  bool Bearing(double u, double v, Eigen::Vector3d* bearing) const;

  // The stored bearing of node (i, j) (pixel position (i·step − 0.5, j·step − 0.5)), unit up to float rounding;
  // false (NaN) outside the model's domain. 0 ≤ i < nodes_x(), 0 ≤ j < nodes_y().
  bool Node(int i, int j, Eigen::Vector3d* bearing) const {
    const float* n = nodes_.data() + (static_cast<size_t>(j) * nodes_x_ + i) * 3;
    *bearing = Eigen::Vector3d(n[0], n[1], n[2]);
    return n[0] == n[0];
  }

  // True when the map was built for exactly these intrinsics (model, size, every parameter bit-equal).
  bool Matches(const CameraIntrinsics& camera) const;

  const CameraIntrinsics& camera() const { return camera_; }
  int step() const { return step_; }
  int nodes_x() const { return nodes_x_; }
  int nodes_y() const { return nodes_y_; }
  size_t MemoryBytes() const { return nodes_.size() * sizeof(float); }

 private:
  PixelRayMap() = default;
  CameraIntrinsics camera_;
  int step_ = 1;
  int nodes_x_ = 0;
  int nodes_y_ = 0;
  std::vector<float> nodes_;  // row-major, 3 floats (bearing x, y, z) per node
};

// A process-wide cache of PixelRayMaps (step 1), keyed by the intrinsics, holding the kCapacity most recently
// used maps; thread-safe. RenderWitnessFrame's overload without a map uses it. Callers that cycle through more
// cameras than kCapacity should build the maps themselves and pass them in.
inline constexpr int kPixelRayMapCacheCapacity = 8;
std::shared_ptr<const PixelRayMap> CachedPixelRayMap(const CameraIntrinsics& camera);

}  // namespace lightcap::sim
