// The session folder (format lightcap.session/1, docs/formats.md "Session folder"): paths and session.yaml.
//
// One folder holds one session, live or simulated; every step reads it and writes results under out/.
//   SessionPaths paths(dir);
//   SessionInfo info = ReadSessionInfo(paths.SessionYaml());
//   Studio studio = ReadSessionStudio(paths);
// Readers throw InputError naming the file, line and field (host style); writers go through a temporary file
// and a rename (common/io/text_file.h), so a reader never sees half a file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "common/studio/studio.h"

namespace lightcap::session {

inline constexpr std::string_view kSessionFormat = "lightcap.session/1";
// The unit id under which the principal camera's pattern detections are logged where no image files exist
// (simulated features level; docs/formats.md "The session log").
inline constexpr std::string_view kPrincipalPseudoUnitId = "principal";

// The files and folders of one session folder. Relative* functions give the path relative to the root, with
// '/' separators, as stored in captures.yaml and ProbeCaptureEvent.image_files.
class SessionPaths {
 public:
  explicit SessionPaths(std::filesystem::path root) : root_(std::move(root)) {}

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path SessionYaml() const { return root_ / "session.yaml"; }
  std::filesystem::path StudioYaml() const { return root_ / "studio.yaml"; }
  std::filesystem::path LogDir() const { return root_ / "log"; }
  // log/features.lclog: the log a recorder or the simulator writes first.
  std::filesystem::path FeaturesLog() const { return LogDir() / "features.lclog"; }
  std::filesystem::path CalibImagesDir(std::string_view camera_id) const;
  // calib/images/<camera_id>/view_NNNN.png
  std::filesystem::path CalibImage(std::string_view camera_id, int view_index) const;
  std::filesystem::path ProbesDir() const { return root_ / "probes"; }
  std::filesystem::path CapturesYaml() const { return ProbesDir() / "captures.yaml"; }
  // probes/response.yaml: the probe camera's inverse response (merging its brackets).
  std::filesystem::path ProbeResponseYaml() const { return ProbesDir() / "response.yaml"; }
  std::filesystem::path BlobsYaml() const { return ProbesDir() / "blobs.yaml"; }
  // probes/probe_NNNN<extension> (".hdr" or ".exr"), probes/probe_NNNN_bK.png,
  // probes/witness/<camera_id>/capture_NNNN.png
  static std::string RelativeProbeHdr(int probe_index, std::string_view extension = ".hdr");
  static std::string RelativeProbeBracket(int probe_index, int bracket_index);
  static std::string RelativeWitnessCapture(std::string_view camera_id, int probe_index);
  std::filesystem::path Resolve(std::string_view relative) const { return root_ / std::filesystem::path(relative); }
  // handeye/: the hand-eye phase's station list (captures.yaml, the probes/captures.yaml format), the probe's
  // pattern points (pattern_points.yaml, simulated features level) or images handeye/capture_NNNN.png.
  std::filesystem::path HandEyeDir() const { return root_ / "handeye"; }
  std::filesystem::path HandEyeCapturesYaml() const { return HandEyeDir() / "captures.yaml"; }
  std::filesystem::path HandEyePointsYaml() const { return HandEyeDir() / "pattern_points.yaml"; }
  static std::string RelativeHandEyeImage(int station_index);
  std::filesystem::path TruthDir() const { return root_ / "truth"; }
  std::filesystem::path TruthYaml() const { return TruthDir() / "truth.yaml"; }
  std::filesystem::path OutDir() const { return root_ / "out"; }
  // out/blobs.yaml: where the host's blob detector writes (same format as probes/blobs.yaml).
  std::filesystem::path OutBlobsYaml() const { return OutDir() / "blobs.yaml"; }

 private:
  std::filesystem::path root_;
};

// "0007" for 7, "12345" for 12345: the NNNN of file names (at least 4 digits).
std::string IndexText(int index);

enum class SessionKind { kSimulated, kLive };
enum class SimulationLevel { kFeatures, kImages };

std::string_view SimulationLevelName(SimulationLevel level);  // "features" / "images"
std::optional<SimulationLevel> SimulationLevelFromName(std::string_view name);

// session.yaml.
struct SessionInfo {
  SessionKind kind = SessionKind::kLive;
  std::string name;
  // Simulated sessions only (required there, absent for live ones).
  std::optional<SimulationLevel> level;
  std::string scenario;  // the scenario's file name, no folder
  uint64_t seed = 0;
  std::optional<int64_t> start_time_ns;
  std::string lightcap_version;
};

std::string SessionInfoToYaml(const SessionInfo& info);
SessionInfo ParseSessionInfo(const std::string& yaml_text, const std::string& file_name_for_errors);
SessionInfo ReadSessionInfo(const std::filesystem::path& path);
void WriteSessionInfo(const SessionInfo& info, const std::filesystem::path& path);

// The session's studio.yaml (LoadStudio: strict, checked).
Studio ReadSessionStudio(const SessionPaths& paths);

// Makes `root` ready to become a session folder: creates it (and its parents) when missing. A folder that
// exists and is not empty is refused with InputError ("DIR: output folder is not empty (use --force to
// replace it)") unless `replace_existing`, which deletes its content first. Then creates log/, probes/, out/.
void PrepareSessionFolder(const std::filesystem::path& root, bool replace_existing);

}  // namespace lightcap::session
