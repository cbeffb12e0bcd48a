// Studio scale through the live path (issue 23) and honest endings of `lightcap demo` and `lightcap run`.
//
// The large scenario (16 witness units + the principal feed, 50 lamps, 200 probes) through `lightcap demo`: real
// lightcap-edge processes and lightcap serve over tcp://127.0.0.1, then the offline pipeline on the recording. It
// must find every lamp seen by ≥ 2 probes, no false light, each within the accuracy the features-level pipeline
// gives on the same scenario: the same pipeline run on `lightcap simulate`'s session of it (the same simulated
// detections, written by the simulator instead of recorded live). The live recording may differ only by what the
// live path loses or reorders; a lost view or probe window moves a lamp by far more than the tolerance, which is
// 2σ of the lamp's own stated uncertainty on top of the features-level error.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "common/session/truth.h"
#include "host/lights/light_compare.h"
#include "host/lights/lights_file.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

const std::string kCli = LIGHTCAP_CLI_PATH;

// The last non-empty line of a command's combined output (stderr comes last: the failure line).
std::string LastLine(const std::string& text) {
  size_t end = text.find_last_not_of('\n');
  if (end == std::string::npos) return "";
  const size_t begin = text.rfind('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

lights::LightComparison Compare(const std::filesystem::path& session, std::vector<lights::LightRecord>* lights) {
  *lights = lights::ReadLightsFile(session / "out/lights.json");
  return lights::CompareLights(*lights, session::ReadTruth(session / "truth/truth.yaml"));
}

TEST(Scale, LargeStudioThroughTheLivePathFindsEveryLampAsAccuratelyAsTheFeaturesLevel) {
  const std::filesystem::path out = testing::ScratchDir();
  const std::string scenario = (testing::SourceDir() / "sim/scenarios/large.yaml").string();
  // The features-level reference: the simulator's own session of the scenario through the same pipeline.
  const testing::CommandResult sim =
      testing::RunCommand(kCli + " simulate " + scenario + " --out " + (out / "features").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const testing::CommandResult run = testing::RunCommand(kCli + " run " + (out / "features").string());
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  // The live path at 8× real time: 440 s of scenario in 55 s.
  const testing::CommandResult demo =
      testing::RunCommand(kCli + " demo --scenario " + scenario + " --speed 8 --out " + (out / "live").string());
  ASSERT_EQ(demo.exit_code, 0) << demo.out << demo.err;
  EXPECT_NE(demo.out.find("phase calibration begins (all 17 units connected)"), std::string::npos) << demo.out;
  const std::filesystem::path live = out / "live/session";
  std::ifstream status_in(live / "status.json");
  const nlohmann::json status = nlohmann::json::parse(status_in);
  EXPECT_EQ(status["units"].size(), 17u);
  EXPECT_EQ(status["missing"], 0);
  EXPECT_TRUE(status["late_joins"].empty()) << status["late_joins"].dump();
  for (const nlohmann::json& u : status["units"]) EXPECT_EQ(u.value("unit_messages_dropped", 0), 0) << u.dump();

  std::vector<lights::LightRecord> live_lights, reference_lights;
  const lights::LightComparison c = Compare(live, &live_lights);
  const lights::LightComparison ref = Compare(out / "features", &reference_lights);
  EXPECT_EQ(c.missed, 0) << c.ToText();
  EXPECT_TRUE(c.false_lights.empty()) << c.ToText();
  ASSERT_EQ(c.lamps.size(), 50u);
  ASSERT_EQ(ref.lamps.size(), 50u);
  for (size_t i = 0; i < c.lamps.size(); ++i) {
    const lights::LampComparison& l = c.lamps[i];
    const lights::LampComparison& r = ref.lamps[i];
    if (l.seen_by < 2) continue;
    ASSERT_NE(l.light, nullptr) << l.lamp->id;
    ASSERT_NE(r.light, nullptr) << r.lamp->id;
    ASSERT_TRUE(l.light->position_sigma_m.has_value()) << l.lamp->id;
    const double sigma_m = l.light->position_sigma_m->norm();
    EXPECT_LE(l.position_error_m, r.position_error_m + 2 * sigma_m)
        << l.lamp->id << ": live " << l.position_error_m << " m, features level " << r.position_error_m << " m";
    if (l.direction_error_deg && r.direction_error_deg && l.light->direction_sigma_deg) {
      const double sigma_deg = *l.light->direction_sigma_deg;
      EXPECT_LE(*l.direction_error_deg, *r.direction_error_deg + 2 * sigma_deg) << l.lamp->id;
    }
  }
}

TEST(Scale, AFailingStageEndsTheRunWithExit2AndItsNameAndClaimsNoOutputs) {
  const std::filesystem::path out = testing::ScratchDir();
  const std::string scenario = (testing::SourceDir() / "sim/scenarios/default.yaml").string();
  const testing::CommandResult sim = testing::RunCommand(kCli + " simulate " + scenario + " --out " + out.string());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  std::filesystem::remove_all(out / "log");  // no recording: calibrate cannot run
  // In a subshell: its stderr joins stdout in order (RunCommand sends the outer stderr to a file).
  const testing::CommandResult r = testing::RunCommand("(" + kCli + " run " + out.string() + " 2>&1)");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const std::string last = LastLine(r.out);
  EXPECT_EQ(last.rfind("lightcap run: stage calibrate failed (exit 2): ", 0), 0u) << r.out;
  EXPECT_EQ(r.out.find("== done"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("== lightcap register"), std::string::npos) << r.out;  // it stopped there
}

TEST(Scale, AFailingStageEndsTheDemoWithExit2AndItsNameAndClaimsNoOutputs) {
  // The default studio with a single calibration view: the live part records it, and calibrate fails (a camera
  // needs ≥ 3 views for its intrinsics); the demo must say so last and claim no output.
  std::ifstream in(testing::SourceDir() / "sim/scenarios/default.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const size_t count = s.find("count: 160");
  ASSERT_NE(count, std::string::npos);
  s.replace(count, 10, "count: 1");
  const std::filesystem::path out = testing::ScratchDir();
  std::ofstream(out / "one_view.yaml") << s;
  const testing::CommandResult r = testing::RunCommand("(" + kCli + " demo --speed 16 --scenario " +
                                                       (out / "one_view.yaml").string() + " --out " +
                                                       (out / "demo").string() + " 2>&1)");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const std::string last = LastLine(r.out);
  EXPECT_EQ(last.rfind("lightcap demo: stage calibrate failed (exit 2): camera ", 0), 0u) << r.out;
  EXPECT_EQ(r.out.find("Outputs:"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("demo done"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("== lightcap register"), std::string::npos) << r.out;  // it stopped there
  EXPECT_FALSE(std::filesystem::exists(out / "demo/session/out/calibration.yaml"));
  EXPECT_FALSE(std::filesystem::exists(out / "demo/session/out/lights.json"));
}

}  // namespace
}  // namespace lightcap
