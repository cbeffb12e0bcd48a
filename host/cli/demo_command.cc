// lightcap demo: the simulated studio end to end with real processes (docs/demo.md, docs/cli.md).
//
// 1. The simulator writes the session's studio, probe blobs, hand-eye points and truth — everything but the log.
// 2. CURVE keypairs for the host and every unit; the studio description gets the units' public keys.
// 3. `lightcap serve` (a child process) binds tcp://127.0.0.1; one `lightcap-edge` per witness camera plus one on
//    the principal camera's feed, each streaming its camera's features of the scenario (source synthetic, level
//    features) at `speed` times real time from a shared time origin.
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
#include "sim/features.h"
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
  double start_delay_s = 4.0;
};

// One scheduled operator action at scenario time t_ns.
struct Action {
  int64_t t_ns;
  nlohmann::json request;
  std::string label;
  bool at_once = false;  // sent as soon as the units start (the first phase's begin), not at t_ns
};

std::vector<Action> Schedule(const sim::GeneratedStudio& g, const sim::Scenario& s) {
  const sim::Timeline& t = g.timeline;
  // Phases begin 0.4 s (scenario time) before their first frame and end 0.3 s after their last: inside the 1 s
  // the simulator leaves between phases, where no unit produces a frame.
  const int64_t before = 4 * kNsPerS / 10, after = 3 * kNsPerS / 10;
  std::vector<Action> a;
  // The first phase (calibration) is asked for as soon as the units start, like a crew that switches the phase on
  // and waits for every unit on the status line before it shows the pattern: the host begins it once every unit is
  // connected, at the latest at its scenario time (the demo sets the wait). Later phases begin at their time.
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
                     const std::string& endpoint, const std::filesystem::path& keys, double speed, int64_t origin) {
  return "format: lightcap.edge/1\nunit_id: " + unit + "\ncamera_id: " + camera +
         "\nmode: idle\nsource:\n  kind: synthetic\n  level: features\n  scenario: " + scenario.string() +
         "\n  camera: " + camera + "\n  speed: " + std::to_string(speed) + "\n  time_origin_ns: " +
         std::to_string(origin) + "\nhost:\n  endpoint: " + endpoint + "\n  curve:\n    secret_key_file: " +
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
  // Every unit's source loads the scenario and simulates its features once at its start
  // (sim/edge_sources/synthetic_features_source.cc): what that takes here; on C cores N units are up after
  // ≈ N·that/C.
  const auto t_sim = std::chrono::steady_clock::now();
  {
    const sim::GeneratedStudio g = sim::GenerateStudio(sim::LoadScenario(scenario_file));
    (void)sim::SimulateFeatures(scenario, g, session::SimulationLevel::kFeatures);
  }
  const double simulation_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_sim).count();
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

  // The scenario starts once the units can be up: --start-delay, or longer where they need it (×2 and 2 s for
  // process start and the CURVE handshake on a loaded machine, at least 1.2 s per unit and core: 17 units of the
  // large studio came up in 11-18 s on 2 busy cores, far more than their simulation's 0.25 s each).
  const double cores = std::max(1u, std::thread::hardware_concurrency());
  const double per_unit_s = std::max(1.2, 2.0 * simulation_s);  // measured: ≈ 2 s of CPU per unit on a busy machine
  const double bring_up_s = per_unit_s * static_cast<double>(units.size()) * 2.0 / cores + 2.0;
  const double start_delay_s = std::max(a.start_delay_s, bring_up_s);
  if (start_delay_s > a.start_delay_s)
    std::printf("   the scenario starts in %.1f s: %zu units each simulate it (%.2f s here) on %.0f cores\n", start_delay_s,
                units.size(), simulation_s, cores);
  const int64_t origin = wire::RealtimeNowNs() + static_cast<int64_t>(start_delay_s * 1e9);
  const double duration_s = static_cast<double>(generated.timeline.end_ns - generated.timeline.start_ns) * 1e-9;
  std::printf("== %zu edge units: lightcap-edge, source synthetic (features), %.0f s of scenario at %gx → %.0f s\n",
              units.size(), duration_s, a.speed, duration_s / a.speed);
  std::vector<std::pair<std::string, pid_t>> unit_pids;
  for (const auto& [unit, camera] : units) {
    const std::filesystem::path config = keys / (unit + ".yaml");
    WriteTextFileAtomically(
        config, EdgeYaml(unit, camera, scenario_file, data, std::filesystem::absolute(keys), a.speed, origin));
    unit_pids.emplace_back(unit, Spawn(edge, {"--config", config.string()}, logs / (unit + ".log")));
  }

  // The operator: phases and captures at their scenario times, mapped onto the shared origin.
  const auto wall_of = [&](int64_t t_ns) {
    return origin + static_cast<int64_t>(static_cast<double>(t_ns - generated.timeline.start_ns) / a.speed);
  };
  int failures = 0;
  int64_t next_progress = 0;
  for (const Action& scheduled : Schedule(generated, scenario)) {
    Action action = scheduled;
    int timeout_ms = 10000;
    if (action.at_once) {  // the host begins it when every unit is connected, at the latest at its time
      const double wait_s = std::max(0.0, static_cast<double>(wall_of(action.t_ns) - wire::RealtimeNowNs()) * 1e-9);
      action.request["wait_s"] = wait_s;
      timeout_ms += static_cast<int>(wait_s * 1000);
    }
    for (int64_t now = wire::RealtimeNowNs(); !action.at_once && now < wall_of(action.t_ns); now = wire::RealtimeNowNs()) {
      if (now >= next_progress) {
        const nlohmann::json s = serve::ControlRequest(control, {{"op", "status"}})["status"];
        std::printf("   %s\n", serve::StatusLine(s).c_str());
        std::fflush(stdout);
        next_progress = now + 5 * kNsPerS;
      }
      std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<int64_t>(wall_of(action.t_ns) - now, 50'000'000)));
    }
    const nlohmann::json reply = serve::ControlRequest(control, action.request, timeout_ms);
    if (!reply.value("ok", false)) {
      ++failures;
      std::fprintf(stderr, "demo: %s: %s\n", action.label.c_str(), reply.value("error", std::string("?")).c_str());
    } else if (action.request["op"] == "phase") {
      std::string detail;
      if (reply.contains("units_missing")) {
        const nlohmann::json& missing = reply["units_missing"];
        detail = missing.empty() ? " (all " + std::to_string(units.size()) + " units connected)"
                                 : " without " + std::to_string(missing.size()) + " units (not connected:";
        for (size_t i = 0; i < missing.size(); ++i) detail += (i ? ", " : " ") + missing[i].get<std::string>();
        if (!missing.empty()) detail += "; they join late)";
      }
      std::printf("   phase %s%s\n", action.label.c_str(), detail.c_str());
      std::fflush(stdout);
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
  cmd->add_option("--start-delay", args->start_delay_s,
                  "at least this many seconds for the units to start before the scenario does (default 4; more "
                  "when many units must each simulate the scenario)")
      ->check(CLI::Range(0.5, 60.0));
  cmd->callback([args, action] { *action = [args] { return Demo(*args); }; });
}

}  // namespace lightcap::cli
