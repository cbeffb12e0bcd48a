// lightcap serve: the live host — ZeroMQ ROUTER with CURVE/ZAP for the edge units, the session recorder, receipts,
// phases, probe-capture marks, status (docs/serve.md).
//
//   ServeOptions o;  o.session_dir = "/data/stage-a";  o.studio_yaml = "studio.yaml";  o.secret_key_file = "host.key";
//   std::atomic<bool> stop{false};                       // set by SIGTERM / SIGINT
//   const int exit_code = RunServer(o, stop);
//
// One thread does all socket work (ROUTER, control REP, timers); a second answers ZAP. Every received message goes
// through serve::Ingest (host/serve/ingest.h), which logs it before it counts as received, so `through` in the
// receipts never covers a message that is not in the log.
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>

#include "common/wire/record_log.h"
#include "proto/lightcap/v1/session.pb.h"

namespace lightcap::serve {

struct ServeOptions {
  std::filesystem::path session_dir;
  // The studio description; empty = the session's own studio.yaml (a resumed or prepared session).
  std::filesystem::path studio_yaml;
  std::string bind = "tcp://*:7700";              // the units' endpoint
  std::string control_bind = "tcp://127.0.0.1:*";  // `lightcap ctl` (JSON over REQ/REP), loopback only
  // The host's CURVE secret key (Z85, 40 characters; its public key goes into every edge.yaml). Required
  // unless `insecure`; every unit must then have its curve_public_key in the studio description.
  std::filesystem::path secret_key_file;
  bool insecure = false;  // plaintext, no authentication: development only
  int receipt_ms = 20;
  double status_interval_s = 2.0;  // the status line on stderr; 0 = none (status.json is written every second)
  wire::FsyncPolicy fsync;
  std::optional<v1::Phase> initial_phase;  // begin this phase at start (tests, a fixed installation)
  double phase_sync_timeout_s = 3.0;       // phase end: how long to wait for the units' acks
  // Phase begin: how long to wait for every expected unit (the studio's cameras with a unit_id) to be connected
  // before the phase begins anyway, the missing ones named (a request's "wait_s" overrides it; 0 = at once).
  double phase_wait_s = 10.0;
};

// Runs until `stop` or a control "stop"; returns the exit code (0 stopped; 2 with one line on stderr for bad
// input: no studio, no key, a port in use).
int RunServer(const ServeOptions& options, const std::atomic<bool>& stop);

// The phase of a name ("calibration", "probing", "hand_eye"); nullopt otherwise.
std::optional<v1::Phase> PhaseFromName(const std::string& name);
const char* PhaseName(v1::Phase phase);

}  // namespace lightcap::serve
