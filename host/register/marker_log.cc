// Witness cameras from calibration.yaml and the session log's marker detections, indexed by time.
#include <algorithm>
#include <cmath>
#include <map>

#include "common/base/error.h"
#include "common/io/calibration_file.h"
#include "common/session/session_log.h"
#include "host/register/rig_registration.h"

namespace lightcap::reg {

std::vector<WitnessCamera> LoadWitnessCameras(const std::filesystem::path& calibration_yaml, const Studio& studio) {
  const MultiCameraCalibration calibration = ReadCalibrationFile(calibration_yaml);
  std::vector<WitnessCamera> cams;
  std::vector<int> offsets;  // of each chosen camera's block in calibration.joint_covariance
  for (const StudioCamera* sc : studio.CamerasWithRole(CameraRole::kWitness)) {
    const CalibratedCamera* cc = calibration.FindCamera(sc->id);
    if (cc == nullptr) continue;  // not calibrated: takes no part
    offsets.push_back(calibration.JointCovarianceOffset(static_cast<std::size_t>(cc - calibration.cameras.data())));
    WitnessCamera w;
    w.id = sc->id;
    w.unit_id = sc->unit_id;
    w.intrinsics = cc->intrinsics;
    w.T_world_cam = cc->T_world_cam;
    if (cc->pose_sigma) w.pose_sigma = *cc->pose_sigma;
    w.intrinsics_sigma = cc->intrinsics_sigma;
    cams.push_back(std::move(w));
  }
  if (cams.empty()) {
    throw InputError(InputLocation{calibration_yaml.string(), 0, "cameras"},
                     "no witness camera of the studio is calibrated in this file");
  }
  if (calibration.joint_covariance) {
    for (std::size_t i = 0; i < cams.size(); ++i) {
      const int ni = 6 + static_cast<int>(cams[i].intrinsics.params.size());
      for (std::size_t j = 0; j < cams.size(); ++j) {
        const int nj = 6 + static_cast<int>(cams[j].intrinsics.params.size());
        cams[i].covariance_with.push_back(calibration.joint_covariance->block(offsets[i], offsets[j], ni, nj));
      }
    }
  }
  return cams;
}

Eigen::MatrixXd PropagateWitnessCovariance(const std::vector<WitnessCamera>& cams,
                                           const std::vector<Eigen::MatrixXd>& G) {
  int m = 0;
  for (const Eigen::MatrixXd& g : G) m = std::max(m, static_cast<int>(g.rows()));
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(m, m);
  bool joint = true;
  for (const WitnessCamera& c : cams) joint = joint && c.covariance_with.size() == cams.size();
  for (std::size_t c = 0; c < cams.size() && c < G.size(); ++c) {
    if (G[c].size() == 0) continue;
    const int nc = 6 + static_cast<int>(cams[c].intrinsics.params.size());
    if (G[c].cols() != nc) continue;
    if (!joint) {
      Eigen::VectorXd var = Eigen::VectorXd::Zero(nc);
      for (int i = 0; i < 6; ++i) var(i) = cams[c].pose_sigma(i) * cams[c].pose_sigma(i);
      if (static_cast<int>(cams[c].intrinsics_sigma.size()) == nc - 6)
        for (int i = 0; i < nc - 6; ++i) var(6 + i) = cams[c].intrinsics_sigma[i] * cams[c].intrinsics_sigma[i];
      out += G[c] * var.asDiagonal() * G[c].transpose();
      continue;
    }
    for (std::size_t d = 0; d < cams.size() && d < G.size(); ++d) {
      if (G[d].size() == 0 || G[d].cols() != cams[c].covariance_with[d].cols()) continue;
      out += G[c] * cams[c].covariance_with[d] * G[d].transpose();
    }
  }
  return 0.5 * (out + out.transpose());
}

MarkerLog::MarkerLog(const session::SessionPaths& paths, const std::vector<WitnessCamera>& cameras,
                     double default_sigma_px) {
  std::map<std::string, int> camera_of_id;
  std::map<std::string, int> camera_of_unit;
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    camera_of_id[cameras[c].id] = static_cast<int>(c);
    if (!cameras[c].unit_id.empty()) camera_of_unit[cameras[c].unit_id] = static_cast<int>(c);
  }
  session::SessionLogReader reader(paths);
  v1::SessionRecord record;
  while (reader.Next(&record)) {
    if (!record.has_envelope()) continue;
    const v1::Envelope& env = record.envelope();
    const std::string& unit = env.header().unit_id();
    if (env.has_hello()) {
      const auto it = camera_of_id.find(env.hello().camera_id());
      if (it != camera_of_id.end()) {
        camera_of_unit[unit] = it->second;
      } else {
        camera_of_unit.erase(unit);
      }
      continue;
    }
    if (!env.has_features() || env.features().markers_size() == 0) continue;
    const auto cam = camera_of_unit.find(unit);
    if (cam == camera_of_unit.end()) continue;
    for (const v1::MarkerDetection& d : env.features().markers()) {
      MarkerObservation o;
      o.camera = cam->second;
      o.color_class = d.color_class();
      o.uv_px = Eigen::Vector2d(d.x(), d.y());
      o.sigma_px = d.sigma_px() > 0 && std::isfinite(d.sigma_px()) ? d.sigma_px() : default_sigma_px;
      o.capture_timestamp_ns = env.header().capture_timestamp_ns();
      o.frame_index = env.features().frame_index();
      observations_.push_back(std::move(o));
    }
  }
  std::stable_sort(observations_.begin(), observations_.end(),
                   [](const auto& a, const auto& b) { return a.capture_timestamp_ns < b.capture_timestamp_ns; });
}

MarkerLog::MarkerLog(std::vector<MarkerObservation> observations) : observations_(std::move(observations)) {
  std::stable_sort(observations_.begin(), observations_.end(),
                   [](const auto& a, const auto& b) { return a.capture_timestamp_ns < b.capture_timestamp_ns; });
}

std::vector<MarkerObservation> MarkerLog::Window(int64_t begin_ns, int64_t end_ns) const {
  const auto lo = std::lower_bound(observations_.begin(), observations_.end(), begin_ns,
                                   [](const MarkerObservation& o, int64_t t) { return o.capture_timestamp_ns < t; });
  const auto hi = std::upper_bound(observations_.begin(), observations_.end(), end_ns,
                                   [](int64_t t, const MarkerObservation& o) { return t < o.capture_timestamp_ns; });
  return lo < hi ? std::vector<MarkerObservation>(lo, hi) : std::vector<MarkerObservation>{};
}

std::vector<MarkerObservation> MarkerLog::Window(int64_t center_ns, double window_s) const {
  const int64_t half = static_cast<int64_t>(std::llround(0.5 * window_s * 1e9));
  return Window(center_ns - half, center_ns + half);
}

std::vector<MarkerObservation> ReadMarkerObservations(const session::SessionPaths& paths,
                                                      const std::vector<WitnessCamera>& cameras, int64_t begin_ns,
                                                      int64_t end_ns) {
  return MarkerLog(paths, cameras).Window(begin_ns, end_ns);
}

}  // namespace lightcap::reg
