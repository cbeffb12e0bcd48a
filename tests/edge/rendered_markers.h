// Test scenes of isolated rig marker spheres rendered by the simulator (exact silhouettes through a distorted lens,
// Lambert shading from a random side, textured background), with the truth of every marker: its silhouette's area
// centroid and the projection of its centre (common/camera/sphere_image.h). Shared by the detector's siting tests
// and the daemon's position tests.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <opencv2/core/mat.hpp>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/image/yuv.h"
#include "common/studio/studio.h"
#include "sim/render/sensor_noise.h"
#include "sim/render/witness_renderer.h"

namespace lightcap::edge::testing {

struct MarkerTruth {
  int color_class = 0;                                    // index into the classes the scene was made with
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();  // silhouette area centroid
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();    // projection of the sphere's centre
  double diameter_px = 0.0;                               // √(4·area/π)
};

struct MarkerScene {
  CameraIntrinsics camera;
  sim::WitnessSceneView view;  // camera frame = world frame (T_world_cam = identity)
  std::vector<MarkerTruth> truth;
};

// The lens of the scenes: pinhole + Brown–Conrady, fx = fy = 0.9·width, mild barrel distortion.
CameraIntrinsics SceneCamera(int width, int height);

// `count` spheres of `diameter_m`, colours cycling through `classes` (their rgb_linear), image diameters uniform in
// [min_px, max_px], centres uniform over the frame; each at least 8 px from the frame's edge and from every other
// marker (the detector's refinement window and ring: 3 blocks). Fewer than `count` when the frame is too full.
// The light comes from a random direction on the camera's side. Deterministic in `seed`.
MarkerScene MakeIsolatedMarkerScene(const std::vector<MarkerColorClass>& classes, int width, int height, int count,
                                    double min_px, double max_px, uint64_t seed, double diameter_m = 0.04);

// The scene's BGR frame with `noise` (RenderWitnessFrame, sRGB output, seeded by `seed`).
cv::Mat RenderScene(const MarkerScene& scene, const sim::SensorNoise& noise, uint64_t seed);

// Writes I420 frames (width·height·3/2 bytes each) as a YUV4MPEG2 file whose colourspace tag names `siting`
// (C420jpeg centre, C420mpeg2 left, C420paldv top-left): what the files source reads with that siting.
void WriteY4m(const std::filesystem::path& path, int width, int height, ChromaSiting siting,
              const std::vector<std::vector<uint8_t>>& i420_frames);

// Size bins by the silhouette's diameter (pixels): [10, 20), [20, 30), [30, 50].
inline int BinOf(double diameter_px) { return diameter_px < 20 ? 0 : diameter_px < 30 ? 1 : 2; }
inline constexpr const char* kBinNames[] = {"10-20 px", "20-30 px", "30-50 px"};

// Position errors against the truth and the σs the detector stated for them.
struct Tally {
  int n = 0;
  double sx = 0, sy = 0, s2 = 0, sigma2 = 0;
  void Add(const Eigen::Vector2d& e, double sigma) {
    ++n, sx += e.x(), sy += e.y(), s2 += e.squaredNorm(), sigma2 += sigma * sigma;
  }
  double Rms() const { return n ? std::sqrt(s2 / n) : 0; }              // 2-D
  double RmsAxis() const { return n ? std::sqrt(s2 / (2.0 * n)) : 0; }  // per axis
  double SigmaRms() const { return n ? std::sqrt(sigma2 / n) : 0; }
  double BiasMax() const { return n ? std::max(std::abs(sx), std::abs(sy)) / n : 0; }
};

}  // namespace lightcap::edge::testing
