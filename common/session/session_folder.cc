// Session folder paths, session.yaml reading/writing and output-folder preparation.
#include "common/session/session_folder.h"

#include <system_error>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "common/io/yaml_reader.h"
#include "common/session/yaml_fields.h"
#include "common/studio/studio_yaml.h"

namespace lightcap::session {

std::string IndexText(int index) {
  std::string digits = std::to_string(index);
  return digits.size() >= 4 ? digits : std::string(4 - digits.size(), '0') + digits;
}

std::filesystem::path SessionPaths::CalibImagesDir(std::string_view camera_id) const {
  return root_ / "calib" / "images" / std::string(camera_id);
}

std::filesystem::path SessionPaths::CalibImage(std::string_view camera_id, int view_index) const {
  return CalibImagesDir(camera_id) / ("view_" + IndexText(view_index) + ".png");
}

std::string SessionPaths::RelativeProbeHdr(int probe_index, std::string_view extension) {
  return "probes/probe_" + IndexText(probe_index) + std::string(extension);
}

std::string SessionPaths::RelativeProbeBracket(int probe_index, int bracket_index) {
  return "probes/probe_" + IndexText(probe_index) + "_b" + std::to_string(bracket_index) + ".png";
}

std::string SessionPaths::RelativeWitnessCapture(std::string_view camera_id, int probe_index) {
  return "probes/witness/" + std::string(camera_id) + "/capture_" + IndexText(probe_index) + ".png";
}

std::string SessionPaths::RelativeHandEyeImage(int station_index) {
  return "handeye/capture_" + IndexText(station_index) + ".png";
}

std::string_view SimulationLevelName(SimulationLevel level) {
  return level == SimulationLevel::kFeatures ? "features" : "images";
}

std::optional<SimulationLevel> SimulationLevelFromName(std::string_view name) {
  if (name == "features") return SimulationLevel::kFeatures;
  if (name == "images") return SimulationLevel::kImages;
  return std::nullopt;
}

std::string SessionInfoToYaml(const SessionInfo& info) {
  std::string out = "# lightcap session; format: docs/formats.md, \"Session folder\".\n";
  out += "format: " + std::string(kSessionFormat) + "\n";
  out += std::string("kind: ") + (info.kind == SessionKind::kSimulated ? "simulated" : "live") + "\n";
  if (!info.name.empty()) out += "name: " + YamlQuoted(info.name) + "\n";
  if (info.kind == SessionKind::kSimulated) {
    out += "level: " + std::string(SimulationLevelName(info.level.value_or(SimulationLevel::kFeatures))) + "\n";
    out += "scenario: " + YamlQuoted(info.scenario) + "\n";
    out += "seed: " + std::to_string(info.seed) + "\n";
  }
  if (info.start_time_ns) out += "start_time_ns: " + std::to_string(*info.start_time_ns) + "\n";
  if (!info.lightcap_version.empty()) out += "lightcap_version: " + YamlQuoted(info.lightcap_version) + "\n";
  return out;
}

SessionInfo ParseSessionInfo(const std::string& yaml_text, const std::string& file_name_for_errors) {
  const YamlDocument doc = YamlDocument::FromText(yaml_text, file_name_for_errors);
  const YamlNode root = doc.Root();
  CheckFormat(root, kSessionFormat);
  root.CheckKeys({"format", "kind", "name", "level", "scenario", "seed", "start_time_ns", "lightcap_version"});
  SessionInfo info;
  info.kind = root.Required("kind").AsChoice({"simulated", "live"}) == 0 ? SessionKind::kSimulated : SessionKind::kLive;
  info.name = root.OptionalString("name", "");
  if (info.kind == SessionKind::kSimulated) {
    info.level = root.Required("level").AsChoice({"features", "images"}) == 0 ? SimulationLevel::kFeatures
                                                                              : SimulationLevel::kImages;
    info.scenario = root.Required("scenario").AsNonEmptyString();
    info.seed = ReadUint64(root.Required("seed"));
  } else {
    for (const char* key : {"level", "scenario", "seed"}) {
      if (const std::optional<YamlNode> n = root.Optional(key)) n->Fail("only for kind simulated");
    }
  }
  if (const std::optional<YamlNode> t = root.Optional("start_time_ns")) info.start_time_ns = ReadInt64(*t);
  info.lightcap_version = root.OptionalString("lightcap_version", "");
  return info;
}

SessionInfo ReadSessionInfo(const std::filesystem::path& path) {
  return ParseSessionInfo(ReadTextFile(path), path.string());
}

void WriteSessionInfo(const SessionInfo& info, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, SessionInfoToYaml(info));
}

Studio ReadSessionStudio(const SessionPaths& paths) { return LoadStudio(paths.StudioYaml()); }

void PrepareSessionFolder(const std::filesystem::path& root, bool replace_existing) {
  std::error_code ec;
  const std::string name = root.string();
  if (std::filesystem::exists(root, ec)) {
    if (!std::filesystem::is_directory(root, ec)) throw InputError(name + ": exists and is not a folder");
    if (!std::filesystem::is_empty(root, ec)) {
      if (!replace_existing) throw InputError(name + ": output folder is not empty (use --force to replace it)");
      for (const std::filesystem::directory_entry& entry : std::filesystem::directory_iterator(root, ec)) {
        std::filesystem::remove_all(entry.path(), ec);
        if (ec) throw InputError(entry.path().string() + ": cannot remove: " + ec.message());
      }
    }
  }
  for (const std::filesystem::path& dir : {root, root / "log", root / "probes", root / "out"}) {
    std::filesystem::create_directories(dir, ec);
    if (ec) throw InputError(dir.string() + ": cannot create folder: " + ec.message());
  }
}

}  // namespace lightcap::session
