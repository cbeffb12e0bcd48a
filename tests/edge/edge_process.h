// Support for the edge's process-level tests: spawning lightcap-edge and the test receiver (through the cross
// emulator in the aarch64 build), CURVE key files, edge.yaml files, and reading the receiver's session log.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/net/curve.h"
#include "proto/lightcap/v1/wire.pb.h"

namespace lightcap::edge::testing {

// A child process with stdout and stderr in one file.
class Process {
 public:
  // Starts `program args...` (prefixed by the cross emulator when there is one); output goes to output_file.
  Process(const std::string& program, const std::vector<std::string>& args, const std::filesystem::path& output_file);
  ~Process();  // SIGKILLs a child still running
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  void Signal(int signal_number) const;
  // The exit code once the child exits within timeout; nullopt if it is still running (or died by a signal: -signal).
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  std::string Output() const;
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  std::filesystem::path output_file_;
};

std::string EdgeBinary();      // lightcap-edge of this build
std::string ReceiverBinary();  // lightcap-test-receiver of this build
// The emulator command line prefix ("" natively, "qemu-aarch64 -L <sysroot> " in the aarch64 build).
std::string EmulatorPrefix();

// Writes a new CURVE keypair as <dir>/<name>.key (0600) and .pub (net::WriteCurveKeypair), replacing any; returns the keys.
net::CurveKeypair WriteKeypair(const std::filesystem::path& dir, const std::string& name);

// Starts the receiver: log at dir/receiver.log, binding `bind`; returns its endpoint (waits for the endpoint file).
struct ReceiverOptions {
  std::string bind = "tcp://127.0.0.1:*";
  bool curve = true;               // host.key as server key, allow unit.pub (in dir)
  std::vector<std::string> extra;  // more arguments, e.g. --commands
  std::string allow_key = "unit";  // which <name>.pub to allow
};
std::unique_ptr<Process> StartReceiver(const std::filesystem::path& dir, const ReceiverOptions& options,
                                       std::string* endpoint, int run = 0);

// edge.yaml in dir, for unit "w01" talking to endpoint; source_yaml and extra_yaml are spliced in verbatim.
std::filesystem::path WriteEdgeConfig(const std::filesystem::path& dir, const std::string& endpoint,
                                      const std::string& source_yaml, const std::string& curve_yaml,
                                      const std::string& extra_yaml = "");
// The CURVE block for the keys in dir: unit.key/unit.pub (or `unit_name`), host.pub (or `server_name`).
std::string CurveYaml(const std::string& unit_name = "unit", const std::string& server_name = "host");

// Every record of a session log decoded (a record that fails to decode fails the caller's test).
std::vector<v1::Envelope> ReadLog(const std::filesystem::path& log);
// Number of records in the log (0 while it does not exist).
size_t CountRecords(const std::filesystem::path& log);
// Waits until the log holds at least n records; false on timeout.
bool WaitForRecords(const std::filesystem::path& log, size_t n, std::chrono::milliseconds timeout);

// Messages of one unit run, by kind, in log order.
struct UnitRun {
  uint64_t boot_id = 0;
  std::vector<uint64_t> sequences;  // of every message, log order
  std::vector<const v1::Envelope*> hellos, heartbeats, features, acks;
};
// The runs point into `log`, which must outlive them.
std::vector<UnitRun> SplitRuns(const std::vector<v1::Envelope>& log, const std::string& unit_id);

}  // namespace lightcap::edge::testing
