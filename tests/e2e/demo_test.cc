// The README's main command, `lightcap demo`, end to end (issue 8 acceptance): real lightcap-edge units and
// lightcap serve over tcp://127.0.0.1 on the built-in default scenario, then the offline pipeline on the recorded
// session. Every lamp within 1 cm, 0.5° of direction and 0.5° of beam angle of the truth, lights.json written,
// and the recording complete (no sequence missing, nothing malformed or refused).
//
// The bounds are the product requirement; what the injected noise allows is far tighter (the demo's
// figures are in docs/demo.md: ≤ 0.9 mm, ≤ 0.35°, ≤ 0.04°), so a regression of the live path (a lost phase, a
// misordered end record, missing captures) fails the registration or the estimate long before these bounds.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "common/session/truth.h"
#include "host/lights/light_compare.h"
#include "host/lights/lights_file.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

TEST(Demo, DefaultStudioLiveEndToEndMeetsTheAcceptanceBounds) {
  const std::filesystem::path out = testing::ScratchDir();
  const testing::CommandResult r =
      testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " demo --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("phase calibration begins"), std::string::npos) << r.out;  // progress is shown
  EXPECT_NE(r.out.find("found 4 of 4 lamps"), std::string::npos) << r.out;        // the paper's table printed
  const std::filesystem::path session = out / "session";
  const std::vector<lights::LightRecord> lights = lights::ReadLightsFile(session / "out/lights.json");
  const session::Truth truth = session::ReadTruth(session / "truth/truth.yaml");
  const lights::LightComparison c = lights::CompareLights(lights, truth);
  EXPECT_EQ(c.missed, 0);
  EXPECT_TRUE(c.false_lights.empty());
  ASSERT_EQ(c.lamps.size(), 4u);
  for (const lights::LampComparison& l : c.lamps) {
    ASSERT_NE(l.light, nullptr) << l.lamp->id;
    EXPECT_LT(l.position_error_m, 0.01) << l.lamp->id;
    ASSERT_TRUE(l.direction_error_deg && l.beam_angle_error_deg) << l.lamp->id;
    EXPECT_LT(*l.direction_error_deg, 0.5) << l.lamp->id;
    EXPECT_LT(std::abs(*l.beam_angle_error_deg), 0.5) << l.lamp->id;
  }
  // The live recording: every unit's run complete, nothing dropped or refused; all 30 probes and 8 stations marked.
  std::ifstream in(session / "status.json");
  const nlohmann::json status = nlohmann::json::parse(in);
  EXPECT_EQ(status["units"].size(), 7u);
  EXPECT_EQ(status["missing"], 0);
  EXPECT_EQ(status["malformed"], 0);
  EXPECT_EQ(status["zap_refused"], 0);
  EXPECT_EQ(status["captures"].size(), 38u);
  for (const nlohmann::json& u : status["units"]) EXPECT_EQ(u.value("unit_messages_dropped", 0), 0) << u.dump();
  for (const char* f : {"out/lights.gltf", "out/lights.usda", "out/report.html", "out/probe_poses.yaml"})
    EXPECT_TRUE(std::filesystem::exists(session / f)) << f;
}

// The start handshake (issue 23): the scenario clock starts only once every unit is connected to serve. Unit
// edge-w3 (camera w3) comes up 15 s late (LIGHTCAP_SIM_SLOW_START delays its source's start, before its hello):
// beyond the fixed estimate the demo used to wait (2 × 7 units × 1.2 s / 2 cores + 2 s = 10.4 s here), after which
// that unit missed the first views, the floor view among them. Now the scenario waits for it: it starts ≥ 15 s
// after the units were spawned, nobody joins late, and every camera (w3 included) sent a frame for every view and
// saw the floor view.
TEST(Demo, AUnitThatComesUpLateDelaysTheScenarioAndMissesNoView) {
  const std::filesystem::path out = testing::ScratchDir();
  const testing::CommandResult r = testing::RunCommand("LIGHTCAP_SIM_SLOW_START=w3:15 " +
                                                       std::string(LIGHTCAP_CLI_PATH) + " demo --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("phase calibration begins (all 7 units connected)"), std::string::npos) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("the scenario starts when all 7 units are connected: after "
                                                     "([0-9.]+) s")))
      << r.out;
  EXPECT_GE(std::stod(m[1]), 15.0) << "the scenario did not wait for the slow unit";
  EXPECT_NE(r.out.find("found 4 of 4 lamps"), std::string::npos) << r.out;

  const std::filesystem::path session = out / "session";
  std::ifstream in(session / "status.json");
  const nlohmann::json status = nlohmann::json::parse(in);
  EXPECT_EQ(status["units"].size(), 7u);
  EXPECT_EQ(status["missing"], 0);
  EXPECT_TRUE(status["late_joins"].empty()) << status["late_joins"].dump();

  const YAML::Node summary = YAML::LoadFile((session / "out/calibration_summary.yaml").string());
  ASSERT_TRUE(summary["coverage"].IsSequence()) << "calibrate lists which camera sent a frame for which view";
  std::set<std::string> cameras;
  bool w3_listed = false;
  for (const YAML::Node& c : summary["coverage"]) {
    const std::string camera = c["camera"].as<std::string>();
    cameras.insert(camera);
    w3_listed |= camera == "w3";
    EXPECT_EQ(c["no_frame"].as<int>(), 0) << camera << ": views missed";
  }
  EXPECT_TRUE(w3_listed);
  EXPECT_EQ(summary["left_out"].size(), 0u);
  bool floor_seen = false;
  for (const YAML::Node& v : summary["views"]) {
    if (!v["world_reference"] || !v["world_reference"].as<bool>()) continue;
    floor_seen = true;
    std::set<std::string> seen;
    for (const YAML::Node& c : v["cameras"]) seen.insert(c.as<std::string>());
    EXPECT_EQ(seen, cameras) << "the floor view is seen by every camera";
  }
  EXPECT_TRUE(floor_seen) << "a floor view placed the world";
}

}  // namespace
}  // namespace lightcap
