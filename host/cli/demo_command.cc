// lightcap demo: the simulated studio end to end with real processes (docs/demo.md, docs/cli.md).
//
// 1. The simulator writes the session's studio, probe blobs, hand-eye points and truth — everything but the log.
// 2. CURVE keypairs for the host and every unit; the studio description gets the units' public keys.
// 3. `lightcap serve` (a child process) binds tcp://127.0.0.1; one `lightcap-edge` per witness camera plus one on
//    the principal camera's feed, each streaming its camera's features of the scenario (source synthetic, level
//    features) at `speed` times real time from a shared time origin.
//    The start handshake: the units are spawned without an origin (edge.yaml source.time_origin_file, a file they
//    wait for); the demo asks serve to begin the calibration phase, which serve does once every expected unit is
//    connected (or after --start-timeout, naming the missing ones); only then is the origin written, shortly
//    ahead. So a unit that is slow to come up delays the scenario instead of missing its first views.
// 4. The demo is the operator: it begins and ends every phase and marks every probe capture and hand-eye station
//    through the control endpoint at the scenario's times, exactly as an operator's tool would.
// 5. The units end with the scenario; the host stops; the offline pipeline runs on the recorded session.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <thread>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "common/net/curve.h"
#include "common/session/session_folder.h"
#include "common/studio/studio_yaml.h"
#include "common/wire/envelope.h"
#include "host/cli/child_process.h"
#include "host/cli/commands.h"
#include "host/serve/control_client.h"
#include "host/serve/status.h"
#include "sim/default_scenario.h"
#include "sim/scenario.h"
#include "sim/session_writer.h"
#include "sim/studio_generator.h"

namespace lightcap::cli {
namespace {

constexpr int64_t kNsPerS = 1'000'000'000;

struct DemoArgs {
  std::string out = "out/demo";
  std::string scenario;
  double speed = 4.0;
  double start_timeout_s = 120.0;
};

// The origin is this far ahead of the moment every connected unit reports the first phase's mode (its heartbeat,
// every 1 s): the units look for the origin file every 20 ms.
constexpr double kOriginLeadS = 0.5;
// At most this long for the connected units to report the mode after the phase began (a SetMode and a heartbeat).
constexpr double kModeConfirmS = 10.0;

// One scheduled operator action at scenario time t_ns.
struct Action {
  int64_t t_ns;
  nlohmann::json request;
  std::string label;
  bool at_once = false;  // the first phase's begin: the start handshake, sent before the origin exists
};

std::vector<Action> Schedule(const sim::GeneratedStudio& g, const sim::Scenario& s) {
  const sim::Timeline& t = g.timeline;
  // Phases begin 0.4 s (scenario time) before their first frame and end 0.3 s after their last: inside the 1 s
  // the simulator leaves between phases, where no unit produces a frame.
  const int64_t before = 4 * kNsPerS / 10, after = 3 * kNsPerS / 10;
  std::vector<Action> a;
  // The first phase (calibration) is asked for as soon as the units are spawned, like a crew that switches the
  // phase on and waits for every unit on the status line before it shows the pattern: the host begins it once
  // every unit is connected, and the scenario clock starts then (StartHandshake). Later phases begin at their time.
  const auto phase = [&](int64_t begin_ns, int64_t end_ns, const char* name) {
    a.push_back({begin_ns - before, {{"op", "phase"}, {"phase", name}, {"action", "begin"}, {"wait_s", 0}},
                 std::string(name) + " begins", a.empty()});
    a.push_back({end_ns + after, {{"op", "phase"}, {"phase", name}, {"action", "end"}}, std::string(name) + " ends"});
  };
  phase(t.calibration_begin_ns, t.calibration_end_ns, "calibration");
  if (s.probing) {
    phase(t.probing_begin_ns, t.probing_end_ns, "probing");
    for (const session::TruthProbe& p : g.truth.probes)
      a.push_back({p.capture_timestamp_ns,
                   {{"op", "capture"}, {"probe_index", p.index}, {"capture_timestamp_ns", p.capture_timestamp_ns}},
                   "probe " + std::to_string(p.index)});
  }
  if (g.truth.hand_eye) {
    phase(t.hand_eye_begin_ns, t.hand_eye_end_ns, "hand_eye");
    for (const session::TruthProbe& p : g.truth.hand_eye->stations)
      a.push_back({p.capture_timestamp_ns,
                   {{"op", "capture"}, {"probe_index", p.index}, {"capture_timestamp_ns", p.capture_timestamp_ns},
                    {"purpose", "hand_eye"}},
                   "hand-eye station " + std::to_string(p.index)});
  }
  std::stable_sort(a.begin(), a.end(), [](const Action& x, const Action& y) {
    return x.at_once != y.at_once ? x.at_once : x.t_ns < y.t_ns;
  });
  return a;
}

std::string EdgeYaml(const std::string& unit, const std::string& camera, const std::filesystem::path& scenario,
                     const std::string& endpoint, const std::filesystem::path& keys, double speed,
                     const std::filesystem::path& origin_file) {
  return "format: lightcap.edge/1\nunit_id: " + unit + "\ncamera_id: " + camera +
         "\nmode: idle\nsource:\n  kind: synthetic\n  level: features\n  scenario: " + scenario.string() +
         "\n  camera: " + camera + "\n  speed: " + std::to_string(speed) + "\n  time_origin_file: " +
         origin_file.string() + "\nhost:\n  endpoint: " + endpoint + "\n  curve:\n    secret_key_file: " +
         (keys / (unit + ".key")).string() + "\n    public_key_file: " + (keys / (unit + ".pub")).string() +
         "\n    server_public_key_file: " + (keys / "host.pub").string() + "\ndelivery:\n  drain_timeout_s: 5\n";
}

nlohmann::json WaitForServe(const std::filesystem::path& session, pid_t serve_pid) {
  for (int i = 0; i < 1000; ++i) {
    int code = 0;
    if (WaitFor(serve_pid, 0, &code)) throw InputError("demo: lightcap serve exited with " + std::to_string(code));
    std::ifstream in(session / "serve.json");
    if (in) {
      try {
        return nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception&) {
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  throw InputError("demo: lightcap serve did not start within 20 s");
}

std::string UnitList(const nlohmann::json& names) {
  std::string list;
  for (const nlohmann::json& n : names) list += (list.empty() ? "" : ", ") + n.get<std::string>();
  return list;
}

// Waits until every connected unit (serve's status, not in units_missing) reports `mode` in its heartbeat, at most
// kModeConfirmS: a frame a unit takes before it applied the phase's SetMode would go out idle, a view lost.
// Returns the units that did not confirm.
std::vector<std::string> WaitForMode(const std::string& control, const nlohmann::json& missing, const std::string& mode) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kModeConfirmS);
  std::vector<std::string> pending;
  do {
    pending.clear();
    const nlohmann::json s = serve::ControlRequest(control, {{"op", "status"}})["status"];
    for (const nlohmann::json& u : s["units"]) {
      const std::string id = u.value("unit_id", "");
      if (std::find(missing.begin(), missing.end(), id) == missing.end() && u.value("mode", "") != mode)
        pending.push_back(id);
    }
    if (pending.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  } while (std::chrono::steady_clock::now() < deadline);
  return pending;
}

void PrintPhaseReply(const std::string& label, const nlohmann::json& reply, size_t units) {
  std::string detail;
  if (reply.contains("units_missing")) {
    const nlohmann::json& missing = reply["units_missing"];
    detail = missing.empty() ? " (all " + std::to_string(units) + " units connected)"
                             : " without " + std::to_string(missing.size()) + " units (not connected: " +
                                   UnitList(missing) + "; they join late)";
  }
  std::printf("   phase %s%s\n", label.c_str(), detail.c_str());
  std::fflush(stdout);
}

// The start handshake: asks serve to begin the first phase once every expected unit is connected (at most
// timeout_s), then writes the scenario's origin, kOriginLeadS ahead, into the file every unit waits for. Returns
// the origin. A refused begin is counted in *failures; the origin is written anyway, so that the units run out.
int64_t StartHandshake(const std::string& control, const Action& first, size_t units, double timeout_s,
                       const std::filesystem::path& origin_file, int* failures) {
  const auto t0 = std::chrono::steady_clock::now();
  std::printf("   waiting for the %zu units to connect to serve (at most %.0f s)\n", units, timeout_s);
  std::fflush(stdout);
  const auto since = [](auto t) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(); };
  nlohmann::json request = first.request;
  request["wait_s"] = timeout_s;
  const nlohmann::json reply =
      serve::ControlRequest(control, request, 10000 + static_cast<int>(timeout_s * 1000));
  const double waited_s = since(t0);
  const nlohmann::json missing = reply.value("units_missing", nlohmann::json::array());
  if (!reply.value("ok", false)) {
    ++*failures;
    std::fprintf(stderr, "demo: %s: %s\n", first.label.c_str(), reply.value("error", std::string("?")).c_str());
    std::printf("   the scenario starts after %.1f s without knowing who is connected (see above)\n", waited_s);
  } else {
    PrintPhaseReply(first.label, reply, units);
    const std::string mode = first.request.value("phase", "") == "probing" ? "tracking" : "calibration";
    for (const std::string& u : WaitForMode(control, missing, mode))
      std::printf("   unit %s did not report the %s mode within %.0f s: it may miss the first frames\n", u.c_str(),
                  mode.c_str(), kModeConfirmS);
    if (missing.empty())
      std::printf("   the scenario starts when all %zu units are connected: after %.1f s (in %s mode after %.1f s)\n",
                  units, waited_s, mode.c_str(), since(t0));
    else
      std::printf("   the scenario starts without %zu of %zu units after %.1f s (not connected: %s)\n",
                  missing.size(), units, waited_s, UnitList(missing).c_str());
  }
  std::fflush(stdout);
  const int64_t origin = wire::RealtimeNowNs() + static_cast<int64_t>(kOriginLeadS * 1e9);
  WriteTextFileAtomically(origin_file, std::to_string(origin) + "\n");
  return origin;
}

int Demo(const DemoArgs& a) {
  const auto t_start = std::chrono::steady_clock::now();
  const std::filesystem::path out = a.out, session = out / "session", keys = out / "keys", logs = out / "logs";
  std::filesystem::create_directories(out);
  std::filesystem::remove_all(keys);
  std::filesystem::remove_all(logs);
  std::filesystem::create_directories(keys);
  std::filesystem::create_directories(logs);
  // The scenario file the units read: the given one, or the built-in default written out.
  std::filesystem::path scenario_file = a.scenario;
  if (scenario_file.empty()) {
    scenario_file = out / sim::kDefaultScenarioFileName;
    WriteTextFileAtomically(scenario_file, std::string(sim::DefaultScenarioText()));
  }
  scenario_file = std::filesystem::absolute(scenario_file);
  const sim::Scenario scenario = sim::LoadScenario(scenario_file);
  const sim::GeneratedStudio generated = sim::GenerateStudio(scenario);

  std::printf("== lightcap %s demo: %s → %s\n", LIGHTCAP_VERSION, scenario_file.filename().c_str(), out.c_str());
  sim::SimulationOptions options;
  options.replace_existing = true;
  options.write_log = false;
  const sim::SimulationSummary summary = sim::WriteSession(scenario, options, session);
  std::printf("   simulated studio: %d witness cameras, %d views, %d probes, %d lamps (the log is recorded live)\n",
              summary.witness_cameras, summary.views, summary.captures, summary.lamps);

  // Keys and the studio's allow-list: every witness unit, and a unit on the principal camera's feed.
  Studio studio = session::ReadSessionStudio(session::SessionPaths(session));
  net::WriteCurveKeypair(keys / "host");
  std::vector<std::pair<std::string, std::string>> units;  // (unit id, camera id)
  for (StudioCamera& c : studio.cameras) {
    if (c.role == CameraRole::kPrincipal && c.unit_id.empty()) c.unit_id = "principal";
    if (c.unit_id.empty() || c.role == CameraRole::kProbe) continue;
    c.curve_public_key = net::WriteCurveKeypair(keys / c.unit_id).public_z85;
    units.emplace_back(c.unit_id, c.id);
  }
  SaveStudio(studio, session::SessionPaths(session).StudioYaml());

  std::printf("== host: lightcap serve on tcp://127.0.0.1 (CURVE, %zu units allowed)\n", units.size());
  const std::filesystem::path self = SelfDir() / "lightcap", edge = SelfDir() / "lightcap-edge";
  if (!std::filesystem::exists(edge)) throw InputError(edge.string() + ": lightcap-edge is not installed beside lightcap");
  std::filesystem::remove(session / "serve.json");
  const pid_t serve_pid = Spawn(self, {"serve", "--session", session.string(), "--key", (keys / "host.key").string(),
                                       "--bind", "tcp://127.0.0.1:*", "--status-interval", "5"},
                                logs / "serve.log");
  const nlohmann::json serve_info = WaitForServe(session, serve_pid);
  const std::string control = serve_info["control_endpoint"], data = serve_info["data_endpoint"];

  // The units wait for their origin in this file (keys/ was emptied above, so there is none yet).
  const std::filesystem::path origin_file = std::filesystem::absolute(keys / "time_origin_ns");
  const double duration_s = static_cast<double>(generated.timeline.end_ns - generated.timeline.start_ns) * 1e-9;
  std::printf("== %zu edge units: lightcap-edge, source synthetic (features), %.0f s of scenario at %gx → %.0f s\n",
              units.size(), duration_s, a.speed, duration_s / a.speed);
  std::vector<std::pair<std::string, pid_t>> unit_pids;
  for (const auto& [unit, camera] : units) {
    const std::filesystem::path config = keys / (unit + ".yaml");
    WriteTextFileAtomically(
        config, EdgeYaml(unit, camera, scenario_file, data, std::filesystem::absolute(keys), a.speed, origin_file));
    unit_pids.emplace_back(unit, Spawn(edge, {"--config", config.string()}, logs / (unit + ".log")));
  }
  const std::vector<Action> schedule = Schedule(generated, scenario);
  int failures = 0;
  const int64_t origin = StartHandshake(control, schedule.front(), units.size(), a.start_timeout_s, origin_file,
                                        &failures);

  // The operator: phases and captures at their scenario times, mapped onto the shared origin.
  const auto wall_of = [&](int64_t t_ns) {
    return origin + static_cast<int64_t>(static_cast<double>(t_ns - generated.timeline.start_ns) / a.speed);
  };
  int64_t next_progress = 0;
  for (const Action& action : schedule) {
    if (action.at_once) continue;  // sent by StartHandshake
    for (int64_t now = wire::RealtimeNowNs(); now < wall_of(action.t_ns); now = wire::RealtimeNowNs()) {
      if (now >= next_progress) {
        const nlohmann::json s = serve::ControlRequest(control, {{"op", "status"}})["status"];
        std::printf("   %s\n", serve::StatusLine(s).c_str());
        std::fflush(stdout);
        next_progress = now + 5 * kNsPerS;
      }
      std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<int64_t>(wall_of(action.t_ns) - now, 50'000'000)));
    }
    const nlohmann::json reply = serve::ControlRequest(control, action.request, 10000);
    if (!reply.value("ok", false)) {
      ++failures;
      std::fprintf(stderr, "demo: %s: %s\n", action.label.c_str(), reply.value("error", std::string("?")).c_str());
    } else if (action.request["op"] == "phase") {
      PrintPhaseReply(action.label, reply, units.size());
    }
  }
  // The units end with the scenario and drain; then the host stops.
  int unit_failures = 0;
  for (const auto& [unit, pid] : unit_pids) {
    int code = 0;
    if (!WaitFor(pid, 30000, &code)) {
      ::kill(pid, SIGTERM);
      WaitFor(pid, 10000, &code);
    }
    if (code != 0) {
      ++unit_failures;
      std::fprintf(stderr, "demo: unit %s exited with %d (see %s)\n", unit.c_str(), code,
                   (logs / (unit + ".log")).c_str());
    }
  }
  const nlohmann::json final_status = serve::ControlRequest(control, {{"op", "status"}})["status"];
  serve::ControlRequest(control, {{"op", "stop"}});
  int serve_code = 0;
  if (!WaitFor(serve_pid, 20000, &serve_code)) ::kill(serve_pid, SIGKILL);
  std::printf("== recorded live session (%s):\n%s", (session / "log/features.lclog").c_str(),
              serve::StatusTable(final_status).c_str());
  if (failures > 0 || unit_failures > 0 || serve_code != 0)
    throw InputError("demo: the live session failed (" + std::to_string(failures) + " operator actions refused, " +
                     std::to_string(unit_failures) + " units failed, serve exit " + std::to_string(serve_code) +
                     "; logs in " + logs.string() + ")");
  const double live_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::printf("== offline pipeline on the recorded session (live part took %.0f s)\n", live_s);
  PipelineOutcome outcome;
  const int code = RunOfflinePipeline(session.string(), true, &outcome);
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::fflush(stdout);
  if (!outcome.failed_stage.empty()) {  // the last line names the stage and its error; no outputs are claimed
    std::fprintf(stderr, "lightcap demo: %s; the recording is in %s/log/, process logs in %s/\n",
                 FailedStageLine(outcome).c_str(), session.c_str(), logs.c_str());
    return 2;
  }
  // Only what was written.
  std::string outputs;
  for (const char* f : {"lights.json", "lights.gltf", "lights.usda", "ies/", "report.html", "calibration.yaml",
                        "hand_eye.yaml", "probe_poses.yaml"})
    if (std::filesystem::exists(session / "out" / f)) outputs += (outputs.empty() ? "" : ", ") + std::string(f);
  std::printf("== demo done in %.0f s%s. Outputs: %s/out/ (%s); the recording %s/log/; process logs %s/\n", total_s,
              code == 1 ? " (some lamps missed or not ok: see the table above)" : "", session.c_str(),
              outputs.empty() ? "none" : outputs.c_str(), session.c_str(), logs.c_str());
  return code;
}

}  // namespace

void RegisterDemoCommand(CLI::App& app, CommandAction* action) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "the simulated studio end to end: real lightcap-edge units and lightcap serve over tcp://127.0.0.1, "
              "then calibrate → handeye → register → estimate → compare → export → report");
  cmd->add_option("--out", args->out, "output folder (default out/demo)");
  cmd->add_option("--scenario", args->scenario, "scenario file (default: the built-in sim/scenarios/default.yaml)");
  cmd->add_option("--speed", args->speed, "scenario seconds per wall-clock second (default 4)")
      ->check(CLI::Range(0.1, 20.0));
  cmd->add_option("--start-timeout", args->start_timeout_s,
                  "the scenario starts once every unit is connected to serve, at the latest after this many seconds "
                  "(then without the missing units, named; default 120)")
      ->check(CLI::Range(1.0, 3600.0));
  cmd->callback([args, action] { *action = [args] { return Demo(*args); }; });
}

}  // namespace lightcap::cli
