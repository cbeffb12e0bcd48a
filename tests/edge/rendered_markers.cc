// Isolated marker scenes for the detector's and the daemon's position tests (tests/edge/rendered_markers.h).
#include "tests/edge/rendered_markers.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

#include "common/camera/sphere_image.h"
#include "common/geometry/rigid3.h"

namespace lightcap::edge::testing {

CameraIntrinsics SceneCamera(int width, int height) {
  CameraIntrinsics c;
  c.model = PinholeBrownConrady{};
  c.width = width;
  c.height = height;
  const double f = 0.9 * width;
  c.params = {f, f, 0.5 * width - 0.5 + 3.2, 0.5 * height - 0.5 - 2.1, -0.12, 0.03, 4e-4, -3e-4, 0.0};
  return c;
}

MarkerScene MakeIsolatedMarkerScene(const std::vector<MarkerColorClass>& classes, int width, int height, int count,
                                    double min_px, double max_px, uint64_t seed, double diameter_m) {
  MarkerScene s;
  s.camera = SceneCamera(width, height);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Eigen::Vector3d light(2 * u01(rng) - 1, 2 * u01(rng) - 1, -(0.3 + 0.7 * u01(rng)));
  s.view.light_direction_world = light.normalized();
  s.view.background.texture_seed = seed;
  constexpr double kGapPx = 8.0;
  for (int attempt = 0; attempt < 50 * count && static_cast<int>(s.truth.size()) < count; ++attempt) {
    const double d_px = min_px + (max_px - min_px) * u01(rng);
    const Eigen::Vector2d uv(u01(rng) * (width - 1), u01(rng) * (height - 1));
    Eigen::Vector3d bearing;
    if (!Unproject(s.camera, uv, &bearing).ok()) continue;
    // Distance for the wanted image size on the axis (the distortion changes it a little off-axis).
    const double z = s.camera.params[0] * diameter_m / d_px;
    const Eigen::Vector3d c_cam = bearing / bearing.z() * z;
    const std::optional<SphereImage> image = ProjectSphere(s.camera, c_cam, 0.5 * diameter_m);
    if (!image) continue;
    const double diameter = std::sqrt(4.0 * image->area_px / std::numbers::pi);
    const Eigen::Vector2d& c = image->centroid_px;
    const double r = 0.5 * diameter + kGapPx;
    if (c.x() < r || c.y() < r || c.x() > width - 1 - r || c.y() > height - 1 - r) continue;
    bool apart = true;
    for (const MarkerTruth& t : s.truth) apart = apart && (t.centroid_px - c).norm() > r + 0.5 * t.diameter_px + 1.0;
    if (!apart) continue;
    MarkerTruth t;
    t.color_class = static_cast<int>(s.truth.size() % classes.size());
    t.centroid_px = c;
    t.centre_px = image->centre_px;
    t.diameter_px = diameter;
    s.truth.push_back(t);
    sim::MarkerView m;
    m.center_world = c_cam;
    m.diameter_m = diameter_m;
    m.rgb_linear = classes[static_cast<std::size_t>(t.color_class)].rgb_linear.value_or(Eigen::Vector3d(0.8, 0.05, 0.04));
    s.view.markers.push_back(m);
  }
  return s;
}

cv::Mat RenderScene(const MarkerScene& scene, const sim::SensorNoise& noise, uint64_t seed) {
  return sim::RenderWitnessFrame(scene.camera, Rigid3d::Identity(), scene.view, noise, seed);
}

void WriteY4m(const std::filesystem::path& path, int width, int height, ChromaSiting siting,
              const std::vector<std::vector<uint8_t>>& i420_frames) {
  std::ofstream out(path, std::ios::binary);
  const char* tag = siting == ChromaSiting::kLeft ? "420mpeg2" : siting == ChromaSiting::kTopLeft ? "420paldv" : "420jpeg";
  out << "YUV4MPEG2 W" << width << " H" << height << " F30:1 Ip A1:1 C" << tag << "\n";
  for (const std::vector<uint8_t>& f : i420_frames) {
    out << "FRAME\n";
    out.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
  }
}

}  // namespace lightcap::edge::testing
