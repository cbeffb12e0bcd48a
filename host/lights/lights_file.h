// out/lights.json (format lightcap.lights/1, docs/formats.md "Light estimates"): writer, finite check, reader.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "host/lights/light_estimator.h"

namespace lightcap::lights {

inline constexpr const char* kLightsFile = "lights.json";
inline constexpr const char* kLightsFormat = "lightcap.lights/1";

// What the file says about its inputs.
struct LightsFileMeta {
  std::string blobs;  // relative to the session folder
  std::string poses;
  std::string probe_camera;
  double centroid_sigma_px = 0.1;
  double brightness_sigma_rel = 0.01;
  double gate_sigma = 5.0;
  double match_angle_deg = 1.0;  // the matching's first-pass angular floor
};

// The JSON text (2-space indented). Throws std::logic_error naming the field when a number is not finite (a bug:
// every undetermined value is null by construction).
std::string LightsJson(const LightEstimates& estimates, const LightsFileMeta& meta);

// LightsJson, then replaces `path` atomically; InputError when it cannot be written.
void WriteLightsFile(const LightEstimates& estimates, const LightsFileMeta& meta, const std::filesystem::path& path);

// What `lightcap compare` and `lightcap export` read back of a light.
struct LightRecord {
  std::string id;
  std::string status;
  std::optional<Eigen::Vector3d> position_m, position_sigma_m, direction;
  std::optional<double> direction_sigma_deg, k1, k1_sigma, k2, k2_sigma, cutoff_half_angle_deg, beam_angle_deg,
      beam_angle_sigma_deg, intensity_cd, intensity_sigma_cd;
  int num_probes = 0;
};

// Reads the lights of a lights.json; InputError "file: field: problem" for a malformed file or another format.
std::vector<LightRecord> ReadLightsFile(const std::filesystem::path& path);

}  // namespace lightcap::lights
