// probes/response.yaml (lightcap.response/1, docs/formats.md "Probe camera response"): the probe camera's inverse
// response, which merges its LDR brackets into linear radiance (host/probe/hdr_merge.h).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lightcap::session {

inline constexpr std::string_view kResponseFormat = "lightcap.response/1";

struct ProbeResponse {
  std::string camera_id;  // the probe camera in studio.yaml
  int bits = 8;           // 8 … 16: DN 0 … 2^bits − 1
  double gain = 1.0;      // radiance units: L = x/(gain·t)
  // Where the table comes from: "simulated" (the simulator's curve), "linear_raw", "calibrated", "recovered".
  std::string source = "calibrated";
  // x ∈ [0, 1] (relative exposure, 1 = the sensor clips) per DN 0 … 2^bits − 1, non-decreasing; the last is the
  // smallest x that clips (a lower bound).
  std::vector<double> exposure_of_dn;
};

std::string ProbeResponseToYaml(const ProbeResponse& response);
// Strict: InputError "file:line: field: problem" (wrong size, a value outside [0, 1], decreasing, …).
ProbeResponse ParseProbeResponse(const std::string& yaml_text, const std::string& file_name_for_errors);
ProbeResponse ReadProbeResponse(const std::filesystem::path& path);
void WriteProbeResponse(const ProbeResponse& response, const std::filesystem::path& path);

}  // namespace lightcap::session
