// Child processes of the CLI: the offline stages (`lightcap run`, `replay`, `demo`) and the demo's real
// `lightcap serve` / `lightcap-edge` processes.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace lightcap::cli {

// Runs this executable with `args` (output passed through) and waits; its exit code (128 + signal if killed).
// With `last_error`: its stderr passes through a pipe, and *last_error is its last line that starts with
// "lightcap: " (the one-line error every command ends with), that prefix removed; empty when there is none.
int RunSelf(const std::vector<std::string>& args, std::string* last_error = nullptr);

// Starts `program` with `args`, stdout and stderr appended to `log_file`; its pid. InputError when fork fails.
pid_t Spawn(const std::filesystem::path& program, const std::vector<std::string>& args,
            const std::filesystem::path& log_file);

// Waits up to timeout_ms for `pid` to exit; true with *exit_code when it did.
bool WaitFor(pid_t pid, int timeout_ms, int* exit_code);

// The folder of this executable (/proc/self/exe), where lightcap-edge is installed beside lightcap.
std::filesystem::path SelfDir();

// How the offline pipeline ended.
struct PipelineOutcome {
  std::string failed_stage;  // empty when every stage ran
  int stage_exit_code = 0;   // the failed stage's
  std::string error;         // its last error line ("" when it printed none)
};

// The offline pipeline of a session folder, stage by stage as child processes: calibrate, handeye (with a
// hand-eye phase), register, blobs (with probe images), estimate, [compare: simulated sessions], export, report.
// Returns 0, 1 when some light is not ok (the outputs hold the others), 2 when a stage failed (it stops there;
// `outcome` says which and why). Prints nothing about the failure: the caller's final line names it.
int RunOfflinePipeline(const std::string& session, bool compare, PipelineOutcome* outcome);

// "stage calibrate failed (exit 2): the floor view ..." — the final line of run, replay and demo.
std::string FailedStageLine(const PipelineOutcome& outcome);

}  // namespace lightcap::cli
