// probes/response.yaml reader and writer (docs/formats.md "Probe camera response").
#include "common/session/response_file.h"

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "common/session/yaml_fields.h"

namespace lightcap::session {

std::string ProbeResponseToYaml(const ProbeResponse& r) {
  std::string out = "# lightcap probe camera response; format: docs/formats.md, \"Probe camera response\".\n";
  out += "format: " + std::string(kResponseFormat) + "\n";
  out += "camera_id: " + YamlQuoted(r.camera_id) + "\n";
  out += "bits: " + std::to_string(r.bits) + "\n";
  out += "gain: " + YamlNumber(r.gain) + "\n";
  out += "source: " + r.source + "\n";
  out += "exposure_of_dn: " + YamlNumbers(r.exposure_of_dn) + "\n";
  return out;
}

ProbeResponse ParseProbeResponse(const std::string& yaml_text, const std::string& file_name_for_errors) {
  const YamlDocument doc = YamlDocument::FromText(yaml_text, file_name_for_errors);
  const YamlNode root = doc.Root();
  CheckFormat(root, kResponseFormat);
  root.CheckKeys({"format", "camera_id", "bits", "gain", "source", "exposure_of_dn"});
  ProbeResponse r;
  r.camera_id = root.Required("camera_id").AsNonEmptyString();
  r.bits = root.Required("bits").AsIntInRange(8, 16);
  r.gain = root.Required("gain").AsPositiveDouble();
  const YamlNode source = root.Required("source");
  static constexpr std::string_view kSources[] = {"simulated", "linear_raw", "calibrated", "recovered"};
  r.source = std::string(kSources[source.AsChoice({"simulated", "linear_raw", "calibrated", "recovered"})]);
  const YamlNode table = root.Required("exposure_of_dn");
  r.exposure_of_dn = table.AsDoubles(static_cast<std::size_t>(1) << r.bits);
  for (std::size_t z = 0; z < r.exposure_of_dn.size(); ++z) {
    const double x = r.exposure_of_dn[z];
    if (!(x >= 0 && x <= 1))
      throw InputError(InputLocation{file_name_for_errors, doc.LineOf("exposure_of_dn"), "exposure_of_dn"},
                       "value " + std::to_string(z) + " is not in [0, 1]");
    if (z > 0 && x < r.exposure_of_dn[z - 1])
      throw InputError(InputLocation{file_name_for_errors, doc.LineOf("exposure_of_dn"), "exposure_of_dn"},
                       "decreases at DN " + std::to_string(z) + " (the response must be monotonic)");
  }
  return r;
}

ProbeResponse ReadProbeResponse(const std::filesystem::path& path) {
  return ParseProbeResponse(ReadTextFile(path), path.string());
}

void WriteProbeResponse(const ProbeResponse& response, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, ProbeResponseToYaml(response));
}

}  // namespace lightcap::session
