// lightcap replay: what a recorded session holds (units, runs, gaps, phases, captures), then the offline pipeline
// on it — the same commands read recorded and simulated features alike (docs/serve.md "Replay", docs/cli.md).
#include <cinttypes>
#include <cstdio>
#include <map>

#include "common/base/error.h"
#include "common/session/session_folder.h"
#include "common/session/session_log.h"
#include "host/cli/child_process.h"
#include "host/cli/commands.h"
#include "host/serve/ingest.h"
#include "host/serve/server.h"

namespace lightcap::cli {
namespace {

struct ReplayArgs {
  std::string session;
  bool summary_only = false;
};

int Replay(const ReplayArgs& a) {
  const session::SessionPaths paths(a.session);
  if (!std::filesystem::exists(paths.SessionYaml()))
    throw InputError(paths.SessionYaml().string() + ": not a session folder (no session.yaml)");
  const Studio studio = session::ReadSessionStudio(paths);
  // The live host's own accounting, replayed: runs, duplicates, sequences never received.
  serve::Ingest ingest(studio, nullptr, false);
  {
    session::SessionLogReader reader(paths);
    if (reader.files().empty()) throw InputError(paths.LogDir().string() + ": no session log (log/*.lclog)");
    ingest.Resume(reader);
    std::printf("== %s: %s\n", paths.LogDir().c_str(), reader.Summary().c_str());
  }
  std::map<std::string, int> phases;
  int captures = 0, hand_eye = 0;
  {
    session::SessionLogReader reader(paths);
    v1::SessionRecord r;
    while (reader.Next(&r)) {
      if (r.has_phase() && r.phase().begin()) ++phases[serve::PhaseName(r.phase().phase())];
      if (r.has_probe_capture()) ++(r.probe_capture().purpose() == v1::CAPTURE_HAND_EYE ? hand_eye : captures);
    }
  }
  std::printf("%-14s %-12s %5s %9s %9s %8s %9s\n", "unit", "camera", "runs", "messages", "frames", "missing",
              "abandoned");
  uint64_t missing = 0;
  for (const auto& [id, u] : ingest.units()) {
    std::printf("%-14s %-12s %5" PRIu64 " %9" PRIu64 " %9" PRIu64 " %8" PRIu64 " %9" PRIu64 "%s\n", id.c_str(),
                u.camera_id.c_str(), u.restarts + 1, u.recorded, u.feature_frames, u.missing, u.abandoned_lost,
                u.known_to_studio ? "" : "  (not in the studio description)");
    missing += u.missing;
  }
  std::string phase_text;
  for (const auto& [name, n] : phases) phase_text += " " + name + " ×" + std::to_string(n);
  std::printf("phases:%s; probe captures %d, hand-eye stations %d; %" PRIu64 " sequences never received\n",
              phase_text.empty() ? " none" : phase_text.c_str(), captures, hand_eye, missing);
  if (a.summary_only) return 0;
  PipelineOutcome outcome;
  const int code = RunOfflinePipeline(a.session, true, &outcome);
  if (!outcome.failed_stage.empty()) {
    std::fflush(stdout);
    std::fprintf(stderr, "lightcap replay: %s\n", FailedStageLine(outcome).c_str());
  }
  return code;
}

}  // namespace

void RegisterReplayCommand(CLI::App& app, CommandAction* action) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand("replay", "summarise a recorded session's log, then re-run the offline pipeline on it");
  cmd->add_option("SESSION", args->session, "session folder")->required();
  cmd->add_flag("--summary-only", args->summary_only, "only the log's summary, no processing");
  cmd->callback([args, action] { *action = [args] { return Replay(*args); }; });
}

}  // namespace lightcap::cli
