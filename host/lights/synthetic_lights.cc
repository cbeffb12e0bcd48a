// A synthetic light-probe scene for tests and benchmarks: probes, lamps, blobs with the DESIGN §2.4–2.5 model.
#include "host/lights/synthetic_lights.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "common/geometry/rotation.h"

namespace lightcap::lights {

double SyntheticLamp::Intensity(double phi_rad) const {
  if (profile) return profile(phi_rad);
  return std::max(0.0, k1 * phi_rad * phi_rad + k2);
}

CameraIntrinsics SyntheticProbeCamera() {
  CameraIntrinsics c;
  c.model = KannalaBrandt{};
  c.width = 6000;
  c.height = 4000;
  c.params = {1160, 1160, 2999.5, 1999.5, 0.02, -0.004, 0.0005, -0.00005};
  return c;
}

namespace {

int GridColumns(int n, const Eigen::Vector2d& size) {
  return std::max(1, static_cast<int>(std::lround(std::sqrt(n * size.x() / size.y()))));
}

// Cell k of a near-square grid of n cells over [lo, hi], a uniform point in the middle half of the cell.
Eigen::Vector2d GridPoint(int k, int n, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, std::mt19937_64& rng) {
  const Eigen::Vector2d size = hi - lo;
  const int cols = GridColumns(n, size);
  const int rows = (n + cols - 1) / cols;
  std::uniform_real_distribution<double> u(0.25, 0.75);
  const int r = k / cols, c = k % cols;
  return lo + Eigen::Vector2d((c + u(rng)) * size.x() / cols, (r + u(rng)) * size.y() / rows);
}

}  // namespace

SyntheticLightScene MakeSyntheticLightScene(const SyntheticSceneOptions& o) {
  SyntheticLightScene s;
  s.camera = SyntheticProbeCamera();
  s.alpha = o.alpha;
  std::mt19937_64 rng(o.seed * 7919 + 17);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uniform = [&](const Eigen::Vector2d& range) { return range.x() + (range.y() - range.x()) * u01(rng); };
  for (int k = 0; k < o.num_probes; ++k) {
    const Eigen::Vector2d xy = GridPoint(k, o.num_probes, o.area_min_m, o.area_max_m, rng);
    const double heading = 2 * M_PI * u01(rng);
    const double tilt = o.max_tilt_deg * M_PI / 180.0 * u01(rng);
    const double tilt_axis = 2 * M_PI * u01(rng);
    // Camera z (optical axis) = world up, turned by the heading, then tilted about a horizontal axis.
    const Eigen::Quaterniond q =
        Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(tilt_axis), std::sin(tilt_axis), 0))) *
        Eigen::Quaterniond(Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()));
    s.true_poses.emplace_back(q, Eigen::Vector3d(xy.x(), xy.y(), uniform(o.probe_height_m)));
  }
  const Eigen::Vector2d lamp_lo = o.area_min_m - Eigen::Vector2d(1, 1), lamp_hi = o.area_max_m + Eigen::Vector2d(1, 1);
  for (int j = 0; j < o.num_lamps; ++j) {
    SyntheticLamp lamp;
    const Eigen::Vector2d xy = GridPoint(j, o.num_lamps, lamp_lo, lamp_hi, rng);
    lamp.position_m = Eigen::Vector3d(xy.x(), xy.y(), uniform(o.lamp_height_m));
    const Eigen::Vector3d aim(o.area_min_m.x() + (o.area_max_m.x() - o.area_min_m.x()) * u01(rng),
                              o.area_min_m.y() + (o.area_max_m.y() - o.area_min_m.y()) * u01(rng),
                              0.5 + 0.7 * u01(rng));
    lamp.direction = (aim - lamp.position_m).normalized();
    lamp.k2 = uniform(o.peak_intensity);
    const double half = 0.5 * uniform(o.beam_angle_deg) * M_PI / 180.0;
    lamp.k1 = -lamp.k2 / (2.0 * half * half);
    s.lamps.push_back(lamp);
  }
  ObserveSyntheticLamps(o, &s);
  return s;
}

void ObserveSyntheticLamps(const SyntheticSceneOptions& o, SyntheticLightScene* s) {
  std::mt19937_64 rng(o.seed * 104729 + 3);
  std::normal_distribution<double> n01(0.0, 1.0);
  s->blobs = session::ProbeBlobs{};
  s->blobs.camera_id = "probe";
  s->blob_lamp.clear();
  s->views.clear();
  for (std::size_t k = 0; k < s->true_poses.size(); ++k) {
    const Rigid3d& T = s->true_poses[k];
    const Rigid3d T_cam_world = T.Inverse();
    std::vector<std::pair<session::ProbeBlob, int>> found;
    for (std::size_t j = 0; j < s->lamps.size(); ++j) {
      const SyntheticLamp& lamp = s->lamps[j];
      const Eigen::Vector3d v = T.translation - lamp.position_m;
      const double d = v.norm();
      const double phi = std::atan2(lamp.direction.cross(v).norm(), lamp.direction.dot(v));
      const double intensity = lamp.Intensity(phi);
      if (!(intensity > 0) || !(d > 0.2)) continue;
      const Eigen::Vector3d p_cam = T_cam_world * lamp.position_m;
      const double theta = std::atan2(p_cam.head<2>().norm(), p_cam.z());
      if (theta > o.max_field_angle_rad) continue;
      const std::optional<Eigen::Vector2d> uv = Project(s->camera, p_cam);
      if (!uv || uv->x() < 0 || uv->y() < 0 || uv->x() > s->camera.width - 1 || uv->y() > s->camera.height - 1)
        continue;
      session::ProbeBlob b;
      const double brightness = intensity * (s->alpha * theta * theta + 1.0) / (d * d);
      b.centroid_px = *uv + o.centroid_sigma_px * Eigen::Vector2d(n01(rng), n01(rng));
      b.brightness_sum = std::max(0.0, brightness * (1.0 + o.brightness_sigma_rel * n01(rng)));
      b.area_px = 50.0;
      b.saturated = o.saturation_brightness > 0 && brightness > o.saturation_brightness;
      found.emplace_back(b, static_cast<int>(j));
    }
    std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
      const Eigen::Vector2d& p = a.first.centroid_px;
      const Eigen::Vector2d& q = b.first.centroid_px;
      return p.y() != q.y() ? p.y() < q.y() : p.x() < q.x();
    });
    session::ProbeBlobList list;
    list.probe_index = static_cast<int>(k);
    std::vector<int> lamp_of;
    for (const auto& [b, j] : found) {
      list.blobs.push_back(b);
      lamp_of.push_back(j);
    }
    s->blobs.probes.push_back(list);
    s->blob_lamp.push_back(lamp_of);
    ProbeView view;
    view.probe_index = static_cast<int>(k);
    view.T_world_cam = T;
    if (o.pose_rotation_sigma_rad > 0 || o.pose_translation_sigma_m > 0) {
      // R_true = R̂·Exp(ω), t_true = t̂ + υ (probe_poses.yaml's convention) ⇒ R̂ = R_true·Exp(−ω), t̂ = t_true − υ.
      const Eigen::Vector3d w = o.pose_rotation_sigma_rad * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      const Eigen::Vector3d t = o.pose_translation_sigma_m * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      view.T_world_cam = Rigid3d(T.rotation * AngleAxisToQuaternion(-w), T.translation - t);
      view.covariance.topLeftCorner<3, 3>() = std::pow(o.pose_rotation_sigma_rad, 2) * Eigen::Matrix3d::Identity();
      view.covariance.bottomRightCorner<3, 3>() = std::pow(o.pose_translation_sigma_m, 2) * Eigen::Matrix3d::Identity();
    }
    s->views.push_back(view);
  }
}

}  // namespace lightcap::lights
