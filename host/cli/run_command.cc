// lightcap run: the offline pipeline of a recorded (or simulated) session, stage by stage (docs/cli.md).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/session/probe_files.h"
#include "common/session/session_folder.h"
#include "host/cli/child_process.h"
#include "host/cli/commands.h"

namespace lightcap::cli {
namespace {

struct RunArgs {
  std::string session;
};

int Run(const RunArgs& args) {
  PipelineOutcome outcome;
  const int code = RunOfflinePipeline(args.session, false, &outcome);
  if (!outcome.failed_stage.empty()) {
    std::fflush(stdout);
    std::fprintf(stderr, "lightcap run: %s\n", FailedStageLine(outcome).c_str());
  }
  return code;
}

}  // namespace

std::string FailedStageLine(const PipelineOutcome& o) {
  return "stage " + o.failed_stage + " failed (exit " + std::to_string(o.stage_exit_code) + "): " +
         (o.error.empty() ? "it printed no error line (see its output above)" : o.error);
}

int RunOfflinePipeline(const std::string& session, bool compare, PipelineOutcome* outcome) {
  const RunArgs args{session};
  const session::SessionPaths paths(args.session);
  if (!std::filesystem::exists(paths.SessionYaml()))
    throw InputError(paths.SessionYaml().string() + ": not a session folder (no session.yaml)");
  // The stages the session's content calls for: hand-eye only with a hand-eye phase, blob detection only where
  // probe images exist (a features-level session has probes/blobs.yaml).
  std::vector<std::vector<std::string>> stages{{"calibrate", args.session}};
  if (std::filesystem::exists(paths.HandEyeCapturesYaml())) stages.push_back({"handeye", args.session});
  stages.push_back({"register", args.session});
  bool images = false;
  if (std::filesystem::exists(paths.CapturesYaml()))
    for (const session::ProbeCapture& c : session::ReadProbeCaptures(paths.CapturesYaml()).captures)
      images = images || !c.hdr_file.empty() || !c.brackets.empty();
  if (images) stages.push_back({"blobs", args.session});
  stages.push_back({"estimate", args.session});
  if (compare && std::filesystem::exists(paths.TruthYaml())) stages.push_back({"compare", args.session});
  stages.push_back({"export", args.session});
  stages.push_back({"report", args.session});
  int worst = 0;
  for (const std::vector<std::string>& stage : stages) {
    std::printf("== lightcap %s\n", stage[0].c_str());
    std::string error;
    const int code = RunSelf(stage, &error);
    // estimate, compare and export exit 1 when some light is not ok: the others are still good, the run goes on.
    const bool partial = code == 1 && (stage[0] == "estimate" || stage[0] == "export" || stage[0] == "compare");
    if (code != 0 && !partial) {
      // Any other failure stops the run (docs/cli.md: 2, a failed stage); its outputs do not exist.
      if (outcome != nullptr) *outcome = PipelineOutcome{stage[0], code, error};
      return 2;
    }
    worst = std::max(worst, code);
  }
  std::printf("== done: %s\n", paths.OutDir().string().c_str());
  return worst;
}

void RegisterRunCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand(
      "run", "the offline pipeline of a session: calibrate, handeye, register, blobs, estimate, export, report");
  auto args = std::make_shared<RunArgs>();
  cmd->add_option("SESSION", args->session, "session folder")->required();
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
