// Building, interpolating and caching the pixel-corner bearing grid of a camera.
#include "sim/render/pixel_ray_map.h"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <list>
#include <mutex>
#include <stdexcept>
#include <string>

namespace lightcap::sim {

PixelRayMap PixelRayMap::Build(const CameraIntrinsics& camera, int step_px) {
  std::string why;
  if (!ValidateIntrinsics(camera, &why)) throw std::invalid_argument("PixelRayMap::Build: " + why);
  if (step_px < 1) throw std::invalid_argument("PixelRayMap::Build: step_px must be >= 1, got " + std::to_string(step_px));
  PixelRayMap map;
  map.camera_ = camera;
  map.step_ = step_px;
  map.nodes_x_ = (camera.width + step_px - 1) / step_px + 1;
  map.nodes_y_ = (camera.height + step_px - 1) / step_px + 1;
  map.nodes_.assign(static_cast<size_t>(map.nodes_x_) * map.nodes_y_ * 3, 0.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::parallel_for_(cv::Range(0, map.nodes_y_), [&](const cv::Range& rows) {
    for (int j = rows.start; j < rows.end; ++j) {
      float* out = map.nodes_.data() + static_cast<size_t>(j) * map.nodes_x_ * 3;
      for (int i = 0; i < map.nodes_x_; ++i, out += 3) {
        Eigen::Vector3d b;
        const Eigen::Vector2d uv(i * step_px - 0.5, j * step_px - 0.5);
        if (Unproject(camera, uv, &b).ok()) {
          out[0] = static_cast<float>(b.x());
          out[1] = static_cast<float>(b.y());
          out[2] = static_cast<float>(b.z());
        } else {
          out[0] = out[1] = out[2] = nan;
        }
      }
    }
  });
  return map;
}

bool PixelRayMap::Bearing(double u, double v, Eigen::Vector3d* bearing) const {
  const double gx = (u + 0.5) / step_;
  const double gy = (v + 0.5) / step_;
  const int i = std::clamp(static_cast<int>(std::floor(gx)), 0, nodes_x_ - 2);
  const int j = std::clamp(static_cast<int>(std::floor(gy)), 0, nodes_y_ - 2);
  const double fx = gx - i;
  const double fy = gy - j;
  const float* n00 = nodes_.data() + (static_cast<size_t>(j) * nodes_x_ + i) * 3;
  const float* n10 = n00 + 3;
  const float* n01 = n00 + static_cast<size_t>(nodes_x_) * 3;
  const float* n11 = n01 + 3;
  const double w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
  Eigen::Vector3d b;
  for (int k = 0; k < 3; ++k) b[k] = w00 * n00[k] + w10 * n10[k] + w01 * n01[k] + w11 * n11[k];
  const double norm = b.norm();
  if (!(norm > 0)) {  // NaN from a node outside the domain
    bearing->setConstant(std::numeric_limits<double>::quiet_NaN());
    return false;
  }
  *bearing = b / norm;
  return true;
}

bool PixelRayMap::Matches(const CameraIntrinsics& camera) const {
  return camera.model.index() == camera_.model.index() && camera.width == camera_.width &&
         camera.height == camera_.height && camera.params.size() == camera_.params.size() &&
         std::memcmp(camera.params.data(), camera_.params.data(), camera.params.size() * sizeof(double)) == 0;
}

std::shared_ptr<const PixelRayMap> CachedPixelRayMap(const CameraIntrinsics& camera) {
  static std::mutex mutex;
  static std::list<std::shared_ptr<const PixelRayMap>> cache;  // most recently used first
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (auto it = cache.begin(); it != cache.end(); ++it) {
      if ((*it)->Matches(camera)) {
        cache.splice(cache.begin(), cache, it);
        return cache.front();
      }
    }
  }
  // Built outside the lock (it takes ~0.1 s); two threads may both build the same map, which is harmless.
  auto map = std::make_shared<const PixelRayMap>(PixelRayMap::Build(camera, 1));
  std::lock_guard<std::mutex> lock(mutex);
  cache.push_front(map);
  while (static_cast<int>(cache.size()) > kPixelRayMapCacheCapacity) cache.pop_back();
  return map;
}

}  // namespace lightcap::sim
