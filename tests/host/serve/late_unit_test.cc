// A unit that comes up late (issue 23): real `lightcap serve` and `lightcap-edge` processes (features-level
// synthetic source, the simulator's frames on a shared scenario clock) over tcp://127.0.0.1. One of the six
// witness units starts 5 s after the calibration phase began: the host names it at the begin and when it joins
// (log and status), the session still calibrates — that camera from the views it saw — and calibrate's summary
// lists the views it sent no frame for. Also the host side of issue 24 item 4: a mode set with `ctl mode` before
// a unit connects is the mode it gets at its hello.
#include "common/io/calibration_file.h"
#include "common/session/session_folder.h"
#include "common/studio/studio_yaml.h"
#include "common/session/truth.h"
#include "tests/host/serve/serve_fixture.h"

namespace lightcap {
namespace {

using edge::testing::Process;
using namespace std::chrono_literals;
using LateUnitTest = serve::testing::ServeFixture;
using serve::testing::kCli;

constexpr double kSpeed = 4.0;
constexpr const char* kLate = "edge-w3";

// The default studio with 100 calibration views (50 s of scenario, 12.5 s at kSpeed) and nothing after them.
std::string CalibrationOnlyScenario() {
  std::ifstream in(lightcap::testing::SourceDir() / "sim/scenarios/default.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const size_t probing = s.find("\nprobing:"), nominal = s.find("\nrig_nominal_error:");
  EXPECT_TRUE(probing != std::string::npos && nominal != std::string::npos && probing < nominal);
  s.erase(probing, nominal - probing);  // no probing, no hand-eye phase
  const size_t count = s.find("count: 160");
  EXPECT_NE(count, std::string::npos);
  s.replace(count, 10, "count: 100");
  return s;
}

std::string Between(const std::string& text, const std::string& from, const std::string& to) {
  const size_t a = text.find(from);
  if (a == std::string::npos) return "";
  const size_t b = text.find(to, a + from.size());
  return text.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

TEST_F(LateUnitTest, AUnitStarted5sAfterTheCalibrationPhaseBeganIsNamedAndItsCameraStillCalibrates) {
  const std::filesystem::path scenario = dir_ / "late.yaml";
  std::ofstream(scenario) << CalibrationOnlyScenario();
  const lightcap::testing::CommandResult sim =
      lightcap::testing::RunCommand(kCli + " simulate " + scenario.string() + " --out " + session().string());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  std::filesystem::remove_all(session() / "log");  // the live host records the log
  // CURVE keys for the host and every witness unit, the studio's allow-list (the units always use CURVE).
  edge::testing::WriteKeypair(dir_, "host");
  const session::SessionPaths paths(session());
  Studio studio = session::ReadSessionStudio(paths);
  for (StudioCamera& c : studio.cameras)
    if (!c.unit_id.empty() && c.role == CameraRole::kWitness)
      c.curve_public_key = edge::testing::WriteKeypair(dir_, c.unit_id).public_z85;
  SaveStudio(studio, paths.StudioYaml());
  Process serve(kCli, {"serve", "--session", session().string(), "--key", (dir_ / "host.key").string(), "--bind",
                       "tcp://127.0.0.1:*", "--status-interval", "0"},
                dir_ / "serve.out");
  for (int i = 0; i < 500 && !std::filesystem::exists(session() / "serve.json"); ++i) std::this_thread::sleep_for(10ms);
  std::ifstream info(session() / "serve.json");
  ASSERT_TRUE(info) << serve.Output();
  endpoint_ = nlohmann::json::parse(info)["data_endpoint"].get<std::string>();

  // The scenario starts 10 s from now (every unit simulates it at its start); the late unit shares the clock.
  const int64_t origin_ns = wire::RealtimeNowNs() + 10'000'000'000;
  // The phase begins this long before the scenario (its first view, the floor view, comes 0.26 s after the origin):
  // `lightcap ctl` is a process, and its phase begin and mode command reach the units in 0.4 s on the loaded
  // machine (measured; with 0.1 s of margin the floor view was lost, and calibrate took view 1 for it).
  constexpr int64_t kPhaseLeadNs = 1'500'000'000;
  const auto start = [&](const std::string& camera) {
    const std::filesystem::path config = dir_ / (camera + ".yaml");
    std::ofstream(config) << "format: lightcap.edge/1\nunit_id: edge-" << camera << "\ncamera_id: " << camera
                          << "\nmode: idle\nsource: {kind: synthetic, level: features, scenario: " << scenario.string()
                          << ", camera: " << camera << ", speed: " << kSpeed << ", time_origin_ns: " << origin_ns
                          << "}\nhost:\n  endpoint: " << endpoint_ << "\n  curve:\n"
                          << edge::testing::CurveYaml("edge-" + camera, "host") << "delivery: {drain_timeout_s: 5}\n";
    return std::make_unique<Process>(edge::testing::EdgeBinary(), std::vector<std::string>{"--config", config.string()},
                                     dir_ / (camera + ".out"));
  };
  std::vector<std::unique_ptr<Process>> units;
  for (const char* camera : {"w0", "w1", "w2", "w4", "w5"}) units.push_back(start(camera));
  ASSERT_TRUE(WaitForUnits(5, /*streaming=*/false));
  ASSERT_LT(wire::RealtimeNowNs(), origin_ns - kPhaseLeadNs)
      << "the units took longer to start than the scenario's head start";
  // The phase begins kPhaseLeadNs before the scenario does, without waiting for the late unit.
  while (wire::RealtimeNowNs() < origin_ns - kPhaseLeadNs) std::this_thread::sleep_for(5ms);
  const nlohmann::json begin = nlohmann::json::parse(Ctl("phase calibration begin --wait 0"));
  const auto began = std::chrono::steady_clock::now();
  EXPECT_EQ(begin["units_missing"], nlohmann::json::array({kLate})) << begin.dump();
  // The synthetic source never drops a frame: started late, it publishes the frames already due at once, so it
  // would still deliver every view. A camera that boots late captures nothing before it is up: the operator holds
  // the late unit idle (a mode set before it connects is the mode of its hello, issue 24) while it catches up to
  // the scenario clock, then lets it stream — its first views are then missing from the log, as on a real stage.
  EXPECT_EQ(nlohmann::json::parse(Ctl(std::string("mode idle --unit ") + kLate))["at_hello"],
            nlohmann::json::array({kLate}));
  std::this_thread::sleep_until(began + std::chrono::nanoseconds(kPhaseLeadNs) + 5s);  // 5 s into the scenario
  units.push_back(start("w3"));
  ASSERT_TRUE(WaitForStatus(
      [](const nlohmann::json& s) {
        for (const nlohmann::json& j : s["late_joins"])
          if (j["unit_id"] == kLate) return true;
        return false;
      },
      "the late unit's join"));
  const nlohmann::json joined = Status();
  std::this_thread::sleep_for(3s);  // its backlog (≤ 8 s of scenario at 10 fps) goes by in idle
  Ctl(std::string("mode calibration --unit ") + kLate);
  for (auto& u : units) EXPECT_EQ(u->Wait(60s), 0) << u->Output();  // the scenario ends; each unit drains
  const nlohmann::json end = nlohmann::json::parse(Ctl("phase calibration end"));
  Ctl("stop");
  EXPECT_EQ(serve.Wait(20s), 0) << serve.Output();

  // Named in the status and the log.
  ASSERT_EQ(joined["late_joins"].size(), 1u) << joined.dump(2);
  EXPECT_EQ(joined["late_joins"][0]["phase"], "calibration");
  EXPECT_GE(joined["late_joins"][0]["after_s"].get<double>(), 5.0);
  EXPECT_TRUE(joined["units_missing"].empty()) << joined.dump(2);
  const std::string log = serve.Output();
  EXPECT_NE(log.find("not connected: edge-w3"), std::string::npos) << log;
  EXPECT_NE(log.find("unit 'edge-w3' joined phase calibration"), std::string::npos) << log;

  // The session calibrates: w3 from the views it saw; the summary lists the views it sent no frame for, which are
  // the first ones (it joined late), and no other witness missed any.
  const lightcap::testing::CommandResult cal = lightcap::testing::RunCommand(kCli + " calibrate " + session().string());
  ASSERT_EQ(cal.exit_code, 0) << cal.out << cal.err;
  EXPECT_NE(cal.out.find("views missing:"), std::string::npos) << cal.out;
  EXPECT_NE(cal.err.find("camera 'w3': no frame for"), std::string::npos) << cal.err;
  std::ifstream summary_in(session() / "out/calibration_summary.yaml");
  std::stringstream summary;
  summary << summary_in.rdbuf();
  // The floor view was recorded: the first view is seen by every on-time camera the truth says sees it (were it
  // lost, calibrate would take the next view for it and place the world wrongly; docs/calibration.md).
  const std::string first_view = Between(summary.str(), "{name: \"view_0000\"", "}");
  for (const char* other : {"w0", "w1", "w2", "w4", "w5"})
    EXPECT_NE(first_view.find(std::string("\"") + other + "\""), std::string::npos)
        << other << " did not see the first view: the floor view was not recorded? " << first_view;
  const std::string w3 = Between(summary.str(), "{camera: \"w3\"", "}");
  ASSERT_FALSE(w3.empty()) << summary.str();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(w3, m, std::regex("no_frame: (\\d+), views_without_a_frame: \\[0, 1, 2"))) << w3;
  // 5 s + 3 s idle at speed 4 is 32 s of scenario: ≥ 35 of the views 0.5 s apart that began 1 s in.
  EXPECT_GE(std::stoi(m[1].str()), 35) << w3;
  for (const char* other : {"w0", "w1", "w2", "w4", "w5"})
    EXPECT_NE(Between(summary.str(), std::string("{camera: \"") + other + "\"", "}").find("no_frame: 0,"),
              std::string::npos)
        << other << ": " << summary.str();
  // The principal camera has no unit here: left out, named.
  EXPECT_NE(Between(summary.str(), "left_out:", "num_rejected").find("principal"), std::string::npos) << summary.str();
  // w3 is calibrated from its views: its position within 5 σ of the truth (per axis, σ from the covariance).
  const MultiCameraCalibration c = ReadCalibrationFile(session() / "out/calibration.yaml");
  const CalibratedCamera* cam = c.FindCamera("w3");
  ASSERT_NE(cam, nullptr);
  ASSERT_TRUE(cam->pose_sigma.has_value());
  const session::Truth truth = session::ReadTruth(session() / "truth/truth.yaml");
  for (const session::TruthCamera& t : truth.cameras) {
    if (t.id != "w3") continue;
    const Eigen::Vector3d error = cam->T_world_cam.translation - t.T_world_cam->translation;
    for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(error[k]), 5 * (*cam->pose_sigma)[3 + k]) << "axis " << k;
  }
  EXPECT_EQ(end["action"], "end");
}

TEST_F(LateUnitTest, AModeSetBeforeAUnitConnectsIsTheModeItGetsAtItsHello) {
  MakeStudio(2);
  auto serve = StartServe("tcp://127.0.0.1:*");  // no phase: idle
  const nlohmann::json mode = nlohmann::json::parse(Ctl("mode tracking"));
  EXPECT_EQ(mode["units"], 0) << mode.dump();
  EXPECT_EQ(mode["at_hello"], nlohmann::json::array({"u0", "u1"})) << mode.dump();
  auto u0 = StartUnit("u0", "u0", 30);
  auto u1 = StartUnit("u1", "u1", 30);
  ASSERT_TRUE(WaitForUnits(2, /*streaming=*/true));  // FeatureFrames flow only in calibration or tracking mode
  // A restart keeps it: the new run is told tracking at its hello too.
  StopUnit(*u0);
  auto u0b = StartUnit("u0", "u0", 30, 1);
  ASSERT_TRUE(WaitForStatus(
      [](const nlohmann::json& s) {
        for (const nlohmann::json& u : s["units"])
          if (u["unit_id"] == "u0" && u["restarts"] == 1 && u["mode"] == "tracking" && u["fps"].get<double>() > 0)
            return true;
        return false;
      },
      "u0's new run in tracking mode"));
  // A phase sets every unit's mode and ends the override; a mode for one unit sticks to that unit only.
  Ctl("phase calibration begin");
  Ctl("phase calibration end");
  StopUnit(*u0b);
  EXPECT_EQ(nlohmann::json::parse(Ctl("mode tracking --unit u0"))["at_hello"], nlohmann::json::array({"u0"}));
  auto u0c = StartUnit("u0", "u0", 30, 2);
  ASSERT_TRUE(WaitForStatus(
      [](const nlohmann::json& s) {
        bool u0_tracking = false, u1_idle = false;
        for (const nlohmann::json& u : s["units"]) {
          u0_tracking = u0_tracking || (u["unit_id"] == "u0" && u["restarts"] == 2 && u["mode"] == "tracking" && u["fps"].get<double>() > 0);
          u1_idle = u1_idle || (u["unit_id"] == "u1" && u["mode"] == "idle");
        }
        return u0_tracking && u1_idle;
      },
      "u0's third run in tracking mode, u1 idle"));
  StopUnit(*u0c);
  StopUnit(*u1);
  StopServe(*serve);
}

}  // namespace
}  // namespace lightcap
