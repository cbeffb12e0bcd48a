// Child processes of the CLI: the offline stages (`lightcap run`, `replay`, `demo`) and the demo's real
// `lightcap serve` / `lightcap-edge` processes.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace lightcap::cli {

// Runs this executable with `args` (output passed through) and waits; its exit code (128 + signal if killed).
int RunSelf(const std::vector<std::string>& args);

// Starts `program` with `args`, stdout and stderr appended to `log_file`; its pid. InputError when fork fails.
pid_t Spawn(const std::filesystem::path& program, const std::vector<std::string>& args,
            const std::filesystem::path& log_file);

// Waits up to timeout_ms for `pid` to exit; true with *exit_code when it did.
bool WaitFor(pid_t pid, int timeout_ms, int* exit_code);

// The folder of this executable (/proc/self/exe), where lightcap-edge is installed beside lightcap.
std::filesystem::path SelfDir();

// The offline pipeline of a session folder, stage by stage as child processes: calibrate, handeye (with a
// hand-eye phase), register, blobs (with probe images), estimate, [compare: simulated sessions], export, report.
// Returns 0, 1 when some light is not ok (the outputs hold the others), 2 when a stage failed.
int RunOfflinePipeline(const std::string& session, bool compare);

}  // namespace lightcap::cli
