// What the exporters write: the session's `ok` lights with their cone fits, the cameras and the probes, in
// lightcap's world frame (z up, metres; docs/exports.md "Frames and units").
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "host/export/spot_cone.h"

namespace lightcap::exporter {

struct ExportLight {
  std::string id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d position_sigma_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit beam axis, world
  double direction_sigma_deg = 0.0;
  double k1 = 0.0, k1_sigma = 0.0, k2 = 0.0, k2_sigma = 0.0;  // I(φ) = k1·φ² + k2 (lights.json units)
  double cutoff_rad = 0.0;                                    // φ0 = √(−k2/k1)
  double beam_angle_deg = 0.0, beam_angle_sigma_deg = 0.0;
  // Peak intensity as exported: candela with a photometric reference, else k2 (relative).
  double intensity = 0.0;
  double intensity_sigma = 0.0;
  int num_probes = 0;
  SpotCone cone;  // FitSpotCone(cutoff_rad)

  // I(φ) in the exported units (intensity·(1 − (φ/φ0)²), 0 beyond φ0).
  double IntensityAt(double phi_rad) const;
};

struct ExportCamera {
  std::string id;
  std::string role;  // "principal", "witness"
  CameraIntrinsics intrinsics;
  Rigid3d T_world_cam;  // OpenCV camera frame → world
};

struct ExportProbe {
  int probe_index = 0;
  Rigid3d T_world_cam;
};

struct ExportScene {
  std::string session_name;
  bool photometric = false;  // intensities in candela; otherwise relative (k2)
  std::vector<ExportLight> lights;
  std::vector<ExportCamera> cameras;
  std::vector<ExportProbe> probes;
  std::vector<std::string> warnings;  // one line each: lights left out, no cameras, ...
  int lights_left_out = 0;            // lights not `ok` (or without the numbers an export needs)
};

// Reads `lights_json` (lightcap.lights/1) and, from the session folder, the cameras (out/calibration.yaml, else
// studio.yaml's posed cameras) and the probes (out/probe_poses.yaml, when present). InputError for a malformed or
// missing lights file.
ExportScene ReadExportScene(const std::filesystem::path& session_dir, const std::filesystem::path& lights_json);

// The light's values as a finite-checked set: throws std::logic_error naming the field when one is not finite
// (a bug: ReadExportScene leaves such lights out).
void CheckFinite(const ExportLight& light);

}  // namespace lightcap::exporter
