// lightcap serve (the live host) and lightcap ctl (its control client) — docs/serve.md, docs/cli.md.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "host/cli/commands.h"
#include "host/serve/control_client.h"
#include "host/serve/server.h"
#include "host/serve/status.h"

namespace lightcap::cli {
namespace {

std::atomic<bool> g_stop{false};
void OnStopSignal(int) { g_stop = true; }

struct ServeArgs {
  serve::ServeOptions options;
  std::string session, studio, key, phase;
  uint32_t fsync_records = 256, fsync_ms = 200;
};

int Serve(ServeArgs& a) {
  a.options.session_dir = a.session;
  a.options.studio_yaml = a.studio;
  a.options.secret_key_file = a.key;
  a.options.fsync = wire::FsyncPolicy{a.fsync_records, a.fsync_ms};
  if (!a.phase.empty()) {
    a.options.initial_phase = serve::PhaseFromName(a.phase);
    if (!a.options.initial_phase) throw InputError("--phase: expected calibration, probing or hand_eye, got '" + a.phase + "'");
  }
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  return serve::RunServer(a.options, g_stop);
}

struct CtlArgs {
  std::string session, verb;
  std::vector<std::string> args;
  bool json = false;
  int64_t index = -1, time_ns = 0;
  std::string purpose = "lights", unit;
  std::vector<std::string> files;
  std::vector<double> exposures;
  uint32_t every = 1;
  int timeout_ms = 10000;
  double wait_s = -1;  // phase begin: how long the host waits for the expected units (-1: its --phase-wait)
};

int Ctl(const CtlArgs& a) {
  const std::string endpoint = serve::ControlEndpointOf(a.session);
  nlohmann::json q;
  if (a.verb == "status" || a.verb == "stop") {
    q["op"] = a.verb;
  } else if (a.verb == "phase") {
    if (a.args.size() != 2) throw InputError("ctl phase: expected NAME begin|end (e.g. lightcap ctl S phase calibration begin)");
    q = {{"op", "phase"}, {"phase", a.args[0]}, {"action", a.args[1]}};
    if (a.wait_s >= 0) q["wait_s"] = a.wait_s;
  } else if (a.verb == "capture") {
    if (a.index < 0) throw InputError("ctl capture: --index N (the probe capture's index) is required");
    q = {{"op", "capture"}, {"probe_index", a.index}, {"purpose", a.purpose}, {"image_files", a.files},
         {"exposure_times_s", a.exposures}};
    if (a.time_ns != 0) q["capture_timestamp_ns"] = a.time_ns;
  } else if (a.verb == "mode") {
    if (a.args.size() != 1) throw InputError("ctl mode: expected MODE (idle, calibration or tracking)");
    q = {{"op", "mode"}, {"mode", a.args[0]}, {"unit", a.unit}, {"pattern_every_nth_frame", a.every}};
  } else {
    throw InputError("ctl: unknown verb '" + a.verb + "' (status, phase, capture, mode, stop)");
  }
  // A phase begin waits for the expected units (the host's --phase-wait, 10 s, or --wait): wait for its reply longer.
  const int timeout_ms = a.verb == "phase" ? a.timeout_ms + static_cast<int>(std::max(a.wait_s, 10.0) * 1000) + 5000
                                           : a.timeout_ms;
  const nlohmann::json reply = serve::ControlRequest(endpoint, q, timeout_ms);
  if (!reply.value("ok", false)) {
    std::fprintf(stderr, "lightcap ctl: %s\n", reply.value("error", std::string("refused")).c_str());
    return 1;
  }
  if (a.verb == "status") {
    std::printf("%s", a.json ? (reply["status"].dump(2) + "\n").c_str() : serve::StatusTable(reply["status"]).c_str());
  } else {
    std::printf("%s\n", reply.dump().c_str());
  }
  return 0;
}

}  // namespace

void RegisterServeCommand(CLI::App& app, CommandAction* action) {
  auto args = std::make_shared<ServeArgs>();
  CLI::App* cmd = app.add_subcommand("serve", "the live host: record every edge unit's messages into a session (docs/serve.md)");
  cmd->add_option("--session", args->session, "session folder (made when missing; resumed when it has a log)")->required();
  cmd->add_option("--studio", args->studio, "studio description with the units' CURVE keys (default: the session's)");
  cmd->add_option("--bind", args->options.bind, "the units' endpoint (default tcp://*:7700)");
  cmd->add_option("--control", args->options.control_bind, "control endpoint (default tcp://127.0.0.1:*)");
  cmd->add_option("--key", args->key, "the host's CURVE secret key file (lightcap-edge --make-keys host)");
  cmd->add_flag("--insecure", args->options.insecure, "plaintext, no authentication (development only)");
  cmd->add_option("--receipt-ms", args->options.receipt_ms, "receipt period while messages arrive (default 20)")
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--status-interval", args->options.status_interval_s, "seconds between status lines (0 = none)")
      ->check(CLI::Range(0.0, 3600.0));
  cmd->add_option("--fsync-records", args->fsync_records, "fsync after this many records (default 256, 0 = never)");
  cmd->add_option("--fsync-ms", args->fsync_ms, "... or this many ms (default 200, 0 = never)");
  cmd->add_option("--phase", args->phase, "begin this phase at start: calibration, probing, hand_eye");
  cmd->add_option("--phase-wait", args->options.phase_wait_s,
                  "seconds a phase begin waits for every expected unit to be connected (default 10, 0 = at once)")
      ->check(CLI::Range(0.0, 3600.0));
  cmd->callback([args, action] { *action = [args] { return Serve(*args); }; });

  auto c = std::make_shared<CtlArgs>();
  CLI::App* ctl = app.add_subcommand("ctl", "control a running lightcap serve: status, phase, capture, mode, stop");
  ctl->add_option("session", c->session, "the session folder lightcap serve records")->required();
  ctl->add_option("verb", c->verb, "status | phase NAME begin|end | capture | mode MODE | stop")->required();
  ctl->add_option("args", c->args, "the verb's arguments");
  ctl->add_flag("--json", c->json, "status: the whole status as JSON");
  ctl->add_option("--index", c->index, "capture: the probe capture's index");
  ctl->add_option("--time", c->time_ns, "capture: its timestamp, ns since the Unix epoch (default: now)");
  ctl->add_option("--purpose", c->purpose, "capture: lights (default) or hand_eye");
  ctl->add_option("--file", c->files, "capture: an image file, relative to the session (repeat per bracket)");
  ctl->add_option("--exposure", c->exposures, "capture: its exposure time in s (one per --file)");
  ctl->add_option("--unit", c->unit, "mode: only this unit (default all)");
  ctl->add_option("--every", c->every, "mode: pattern on every Nth frame (default 1)");
  ctl->add_option("--wait", c->wait_s, "phase begin: seconds to wait for the expected units (default: the host's)")
      ->check(CLI::Range(0.0, 3600.0));
  ctl->add_option("--timeout-ms", c->timeout_ms, "how long to wait for the reply (default 10000)");
  ctl->callback([c, action] { *action = [c] { return Ctl(*c); }; });
}

}  // namespace lightcap::cli
