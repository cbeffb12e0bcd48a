// Calibration input rules and names for messages.
#include "host/calib/calibration_data.h"

#include <cmath>
#include <set>
#include <utility>

namespace lightcap::calib {

std::string CameraName(const CalibrationData& data, int camera) {
  if (camera >= 0 && camera < data.NumCameras()) return "camera '" + data.cameras[camera].id + "'";
  return "camera #" + std::to_string(camera);
}

std::string ViewName(const CalibrationData& data, int view) {
  if (view >= 0 && view < data.NumViews()) return "view '" + data.view_names[view] + "'";
  return "view #" + std::to_string(view);
}

std::string FindDataProblem(const CalibrationData& data) {
  if (data.cameras.empty()) return "no cameras to calibrate";
  std::set<std::string> ids;
  for (int c = 0; c < data.NumCameras(); ++c) {
    const CameraToCalibrate& cam = data.cameras[c];
    if (cam.id.empty()) return "camera #" + std::to_string(c) + " has an empty id";
    if (!ids.insert(cam.id).second) return "camera id '" + cam.id + "' appears twice";
    if (cam.width < 1 || cam.height < 1) {
      return CameraName(data, c) + ": image size must be ≥ 1 px, got " + std::to_string(cam.width) + "x" +
             std::to_string(cam.height);
    }
  }
  if (data.object_points.size() < 4) {
    return "the pattern has " + std::to_string(data.object_points.size()) + " points, need at least 4";
  }
  for (const Eigen::Vector3d& p : data.object_points) {
    if (!p.allFinite()) return "the pattern has a non-finite object point";
  }
  const int num_points = static_cast<int>(data.object_points.size());
  std::set<std::pair<int, int>> seen;
  for (std::size_t i = 0; i < data.observations.size(); ++i) {
    const PatternObservation& o = data.observations[i];
    const std::string where = "observation #" + std::to_string(i);
    if (o.camera < 0 || o.camera >= data.NumCameras())
      return where + ": camera index " + std::to_string(o.camera) + " out of range";
    if (o.view < 0 || o.view >= data.NumViews())
      return where + ": view index " + std::to_string(o.view) + " out of range";
    const std::string who = CameraName(data, o.camera) + ", " + ViewName(data, o.view);
    if (!seen.insert({o.camera, o.view}).second) return who + ": observed twice";
    if (o.image_points.size() != o.point_ids.size()) {
      return who + ": " + std::to_string(o.image_points.size()) + " image points but " +
             std::to_string(o.point_ids.size()) + " point ids";
    }
    if (!std::isfinite(o.sigma_px) || !(o.sigma_px > 0)) return who + ": sigma_px must be finite and > 0";
    std::set<int> point_set;
    for (std::size_t k = 0; k < o.point_ids.size(); ++k) {
      const int id = o.point_ids[k];
      if (id < 0 || id >= num_points) return who + ": point id " + std::to_string(id) + " out of range";
      if (!point_set.insert(id).second) return who + ": point id " + std::to_string(id) + " appears twice";
      if (!o.image_points[k].allFinite()) return who + ": image point " + std::to_string(id) + " is not finite";
    }
  }
  if (data.world_reference) {
    const int v = data.world_reference->view;
    if (v < 0 || v >= data.NumViews()) return "world reference view index " + std::to_string(v) + " out of range";
    bool observed = false;
    for (const PatternObservation& o : data.observations) observed = observed || (o.view == v && !o.point_ids.empty());
    if (!observed) return "the world reference " + ViewName(data, v) + " is seen by no camera";
  }
  return "";
}

}  // namespace lightcap::calib
