// lightcap run: the offline pipeline of a recorded (or simulated) session, stage by stage (docs/cli.md).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/session/probe_files.h"
#include "common/session/session_folder.h"
#include "host/cli/commands.h"

namespace lightcap::cli {
namespace {

struct RunArgs {
  std::string session;
};

// Runs this executable with `args` (a child process, its output passed through); its exit code.
int RunStage(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  static char self_name[] = "lightcap";
  argv.push_back(self_name);
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) throw InputError("lightcap run: cannot start a stage (fork failed)");
  if (pid == 0) {
    ::execv("/proc/self/exe", argv.data());
    std::fprintf(stderr, "lightcap run: cannot run /proc/self/exe\n");
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

int Run(const RunArgs& args) {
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
  stages.push_back({"export", args.session});
  stages.push_back({"report", args.session});
  int worst = 0;
  for (const std::vector<std::string>& stage : stages) {
    std::printf("== lightcap %s\n", stage[0].c_str());
    const int code = RunStage(stage);
    // estimate and export exit 1 when some light is not ok: the others are still good, the run goes on.
    const bool partial = code == 1 && (stage[0] == "estimate" || stage[0] == "export");
    if (code != 0 && !partial) {
      std::fprintf(stderr, "lightcap run: stopped: lightcap %s exited with %d\n", stage[0].c_str(), code);
      return code == 1 ? 1 : 2;
    }
    worst = std::max(worst, code);
  }
  std::printf("== done: %s\n", paths.OutDir().string().c_str());
  return worst;
}

}  // namespace

void RegisterRunCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand(
      "run", "the offline pipeline of a session: calibrate, handeye, register, blobs, estimate, export, report");
  auto args = std::make_shared<RunArgs>();
  cmd->add_option("SESSION", args->session, "session folder")->required();
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
