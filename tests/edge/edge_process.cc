// Process, key, config and log helpers of the edge tests (see edge_process.h).
#include "tests/edge/edge_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "common/net/curve.h"
#include "common/wire/envelope.h"
#include "common/wire/record_log.h"

extern char** environ;

namespace lightcap::edge::testing {

std::string EdgeBinary() { return LIGHTCAP_EDGE_BIN; }
std::string ReceiverBinary() { return LIGHTCAP_TEST_RECEIVER_BIN; }

std::string EmulatorPrefix() {
  const std::string prefix = LIGHTCAP_TEST_EMULATOR;  // e.g. "/usr/bin/qemu-aarch64 -L <sysroot>"; "" natively
  return prefix.empty() ? "" : prefix + " ";
}

Process::Process(const std::string& program, const std::vector<std::string>& args,
                 const std::filesystem::path& output_file)
    : output_file_(output_file) {
  std::vector<std::string> argv_strings;
  std::istringstream emulator(EmulatorPrefix());
  for (std::string word; emulator >> word;) argv_strings.push_back(word);
  argv_strings.push_back(program);
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : argv_strings) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, output_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  if (posix_spawnp(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
  posix_spawn_file_actions_destroy(&actions);
}

Process::~Process() {
  if (pid_ > 0 && !reaped_) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
}

void Process::Signal(int signal_number) const {
  if (pid_ > 0 && !reaped_) kill(pid_, signal_number);
}

std::optional<int> Process::Wait(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return -1000;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      reaped_ = true;
      return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::string Process::Output() const {
  std::ifstream in(output_file_);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

net::CurveKeypair WriteKeypair(const std::filesystem::path& dir, const std::string& name) {
  std::filesystem::remove(dir / (name + ".key"));  // a test may make a key again; the library never overwrites
  std::filesystem::remove(dir / (name + ".pub"));
  return net::WriteCurveKeypair(dir / name);
}

std::unique_ptr<Process> StartReceiver(const std::filesystem::path& dir, const ReceiverOptions& options,
                                       std::string* endpoint, int run) {
  const std::filesystem::path endpoint_file = dir / "receiver.endpoint";
  std::filesystem::remove(endpoint_file);
  std::vector<std::string> args = {
      "--log", (dir / "receiver.log").string(), "--endpoint-file", endpoint_file.string(), "--bind", options.bind};
  if (options.curve) {
    args.insert(args.end(), {"--server-secret", (dir / "host.key").string(), "--allow",
                             (dir / (options.allow_key + ".pub")).string()});
  }
  args.insert(args.end(), options.extra.begin(), options.extra.end());
  auto process = std::make_unique<Process>(ReceiverBinary(), args, dir / ("receiver." + std::to_string(run) + ".out"));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!std::filesystem::exists(endpoint_file) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::ifstream in(endpoint_file);
  in >> *endpoint;
  return process;
}

std::string CurveYaml(const std::string& unit_name, const std::string& server_name) {
  return "    secret_key_file: " + unit_name + ".key\n    public_key_file: " + unit_name +
         ".pub\n    server_public_key_file: " + server_name + ".pub\n";
}

std::filesystem::path WriteEdgeConfig(const std::filesystem::path& dir, const std::string& endpoint,
                                      const std::string& source_yaml, const std::string& curve_yaml,
                                      const std::string& extra_yaml) {
  const std::filesystem::path path = dir / "edge.yaml";
  std::ofstream out(path);
  out << "format: lightcap.edge/1\nunit_id: w01\ncamera_id: w01\nmode: tracking\n"
      << "source:\n"
      << source_yaml << "host:\n  endpoint: " << endpoint
      << "\n  curve:" << (curve_yaml == "none" ? " none\n" : "\n" + curve_yaml) << extra_yaml;
  return path;
}

std::vector<v1::Envelope> ReadLog(const std::filesystem::path& log) {
  std::vector<v1::Envelope> out;
  wire::RecordReader reader;
  std::string why, payload;
  if (!reader.Open(log, &why)) return out;
  while (reader.Next(&payload)) {
    v1::Envelope e;
    if (wire::DecodeEnvelope(payload.data(), payload.size(), &e) != wire::DecodeStatus::kOk) e.Clear();
    out.push_back(std::move(e));
  }
  return out;
}

size_t CountRecords(const std::filesystem::path& log) {
  wire::RecordReader reader;
  std::string why, payload;
  if (!std::filesystem::exists(log) || !reader.Open(log, &why)) return 0;
  size_t n = 0;
  while (reader.Next(&payload)) ++n;
  return n;
}

bool WaitForRecords(const std::filesystem::path& log, size_t n, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (CountRecords(log) < n) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

std::vector<UnitRun> SplitRuns(const std::vector<v1::Envelope>& log, const std::string& unit_id) {
  std::vector<UnitRun> runs;
  std::map<uint64_t, size_t> index;
  for (const v1::Envelope& e : log) {
    if (e.header().unit_id() != unit_id) continue;
    auto [it, inserted] = index.try_emplace(e.header().boot_id(), runs.size());
    if (inserted) {
      runs.emplace_back();
      runs.back().boot_id = e.header().boot_id();
    }
    UnitRun& run = runs[it->second];
    run.sequences.push_back(e.header().sequence());
    if (e.has_hello()) run.hellos.push_back(&e);
    if (e.has_heartbeat()) run.heartbeats.push_back(&e);
    if (e.has_features()) run.features.push_back(&e);
    if (e.has_ack()) run.acks.push_back(&e);
  }
  return runs;
}

}  // namespace lightcap::edge::testing
