// Writes a simulated session folder (docs/formats.md "Session folder") from a scenario: the library entry point
// behind `lightcap simulate`.
//
//   const Scenario scenario = LoadScenario("sim/scenarios/default.yaml");
//   SimulationOptions options;
//   options.level = session::SimulationLevel::kFeatures;
//   const SimulationSummary summary = WriteSession(scenario, options, "/tmp/session");
//   std::cout << summary.ToText();
//
// Byte-identical output for the same scenario and seed. Host style: InputError for a bad output folder or a
// file that cannot be written; warnings about the studio's coverage are returned, not printed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "common/session/session_folder.h"
#include "sim/scenario.h"

namespace lightcap::sim {

struct SimulationOptions {
  session::SimulationLevel level = session::SimulationLevel::kFeatures;
  // Replace a non-empty output folder (its content is deleted first); otherwise such a folder is refused.
  bool replace_existing = false;
  // Write log/features.lclog. False for a live session whose log the host records (`lightcap demo`: the edge
  // units stream the witness and principal features and the host logs phases and probe captures itself).
  bool write_log = true;
};

// Progress of the long part (rendering at images level): `done` of `total` items of `stage`.
struct SimulationProgress {
  std::string_view stage;
  int done = 0;
  int total = 0;
};
using ProgressCallback = std::function<void(const SimulationProgress&)>;

struct SimulationSummary {
  int witness_cameras = 0;
  int cameras = 0;  // all cameras, probe included
  int views = 0;
  int captures = 0;
  int lamps = 0;
  uint64_t records = 0;         // session-log records written
  uint64_t feature_frames = 0;  // FeatureFrames produced (lost ones included)
  uint64_t moving_frames = 0;
  uint64_t blobs = 0;
  uint64_t images = 0;                // image files written (images level)
  std::vector<std::string> files;     // every file written, relative to the session folder, sorted
  std::vector<std::string> warnings;  // GenerateStudio's
  // A few lines: counts and the folder; warnings are not included.
  std::string ToText() const;
};

// Makes the session folder `out_dir` (see PrepareSessionFolder for an existing folder) and writes every file of
// the level. `progress` (optional) is called after every rendered image and once per stage at the features
// level.
SimulationSummary WriteSession(const Scenario& scenario, const SimulationOptions& options,
                               const std::filesystem::path& out_dir, const ProgressCallback& progress = {});

}  // namespace lightcap::sim
