// lightcap estimate and lightcap compare as processes on a simulated session: exit codes, one-line errors,
// lights.json, the paper's table.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include <cmath>

#include "common/session/truth.h"
#include "tests/host/lights/lights_session.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using RunResult = lightcap::testing::CommandResult;

// `lightcap ARGS`, stdout and stderr captured apart.
RunResult RunCli(const std::string& args) { return lightcap::testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " " + args); }

// Without poses estimate is bad input (exit 2, one line saying what to run); with the true poses every lamp is
// found and compare prints its table with every lamp found (exit 0); a lux reading gives candela; compare without
// a truth is exit 2.
TEST(LightsCli, EstimateAndCompareASimulatedSession) {
  const std::filesystem::path dir = testing::ScratchDir() / "session";
  const std::string scenario = (testing::SourceDir() / "sim" / "scenarios" / "default.yaml").string();
  RunResult r = RunCli("simulate " + scenario + " --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("estimate " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "lightcap: " + (dir / "out" / "probe_poses.yaml").string() +
                ": no probe poses (run lightcap register SESSION first, or pass --poses FILE or --truth-poses)\n");
  r = RunCli("compare " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no lights (run lightcap estimate SESSION first)"), std::string::npos) << r.err;

  r = RunCli("estimate " + dir.string() + " --truth-poses");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("4 lights (0 not ok), 0 single-probe blobs"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "lights.json"));
  r = RunCli("compare " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("found 4 of 4 lamps seen by >= 2 probes, 0 missed, 0 false lights"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lamp key = light"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("beam angle (deg)"), std::string::npos) << r.out;

  r = RunCli("estimate " + dir.string() + " --truth-poses --lux 150@2.5:L00 --out " + (dir / "lux.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "lux.json");
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"intensity_cd\": 937.5"), std::string::npos);  // 150 lx · 2.5² m² on L00's axis
  r = RunCli("estimate " + dir.string() + " --truth-poses --lux 150 --out " + (dir / "bad.json").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--lux: '150' is not E@D or E@D:LIGHT"), std::string::npos) << r.err;

  std::filesystem::remove_all(dir / "truth");
  r = RunCli("compare " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no truth (lightcap compare needs a simulated session)"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir.parent_path());
}

// The whole pipeline as a user runs it on the simulated default studio: lightcap run (calibrate → handeye → register →
// estimate → export → report, each a process), then compare. Every lamp is found (compare exits 0) and each is within the bars — position 1 cm,
// direction 0.5°, beam angle 0.5°, k2 2 % — and within 4σ of the σs lights.json states (docs/lights.md "Measured":
// the errors are ~0.5 mm, ≤ 0.35°, ≤ 0.04°, ≤ 0.4 %; the direction bar is the tight one, for the kicker lamp,
// whose σ is 0.27°).
TEST(LightsCli, WholePipelineOnTheDefaultStudio) {
  const std::filesystem::path dir = testing::ScratchDir() / "session";
  const std::string scenario = (testing::SourceDir() / "sim" / "scenarios" / "default.yaml").string();
  RunResult run = RunCli("run " + dir.string());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err, "lightcap: " + (dir / "session.yaml").string() + ": not a session folder (no session.yaml)\n");
  // lightcap run: calibrate → handeye → register → estimate → export → report (no blobs stage at features level).
  for (const std::string& step : {"simulate " + scenario + " --out " + dir.string(), "run " + dir.string()}) {
    run = RunCli(step);
    ASSERT_EQ(run.exit_code, 0) << step << "\n" << run.out << run.err;
  }
  for (const char* stage : {"calibrate", "handeye", "register", "estimate", "export", "report"})
    EXPECT_NE(run.out.find(std::string("== lightcap ") + stage + "\n"), std::string::npos) << stage;
  EXPECT_EQ(run.out.find("== lightcap blobs"), std::string::npos);
  for (const char* file : {"calibration.yaml", "hand_eye.yaml", "probe_poses.yaml", "lights.json", "lights.gltf",
                           "lights.usda", "report.html"})
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / file)) << file;
  const RunResult r = RunCli("compare " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  std::printf("%s", r.out.c_str());
  std::ifstream in(dir / "out" / "lights.json");
  EXPECT_EQ(nlohmann::json::parse(in)["poses"], "out/probe_poses.yaml");
  lights::testing::ExpectLightsMatchTruth(dir / "out" / "lights.json",
                                          session::ReadTruth(dir / "truth" / "truth.yaml"));
  std::filesystem::remove_all(dir.parent_path());
}

// lightcap radiometric on the simulated lens bench: bad input is exit 2 with one line, a gate no blob passes is a
// refused fit (exit 1, says why), with the true poses α is written and within 4σ of the simulator's; lightcap
// estimate then takes α from out/radiometric.yaml (before studio.yaml's) and says so.
TEST(LightsCli, RadiometricCalibrationFeedsEstimate) {
  const std::filesystem::path scratch = testing::ScratchDir();  // fresh on every call: once per test
  const std::filesystem::path bench = scratch / "bench";
  const std::string scenarios = (testing::SourceDir() / "sim" / "scenarios").string();
  RunResult r = RunCli("simulate " + scenarios + "/radiometric.yaml --out " + bench.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("radiometric " + bench.string() + " --lamp 0,0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "lightcap: --lamp: '0,0' is not X,Y,Z (the lamp's position in metres, world)\n");
  r = RunCli("radiometric " + bench.string() + " --lamp 0,0,3.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no probe poses (run lightcap register SESSION first"), std::string::npos) << r.err;
  r = RunCli("radiometric " + bench.string() + " --lamp 0,0,3.5 --truth-poses --max-angle 1e-6");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("0 samples of the lamp, need 6"), std::string::npos) << r.err;
  r = RunCli("radiometric " + bench.string() + " --lamp 0,0,3.5 --truth-poses");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("from 145 samples"), std::string::npos) << r.out;
  const std::filesystem::path file = bench / "out" / "radiometric.yaml";
  ASSERT_TRUE(std::filesystem::exists(file));
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto number = [&](const std::string& key) {
    const std::size_t at = text.find("\n" + key + ": ");
    return at == std::string::npos ? std::nan("") : std::stod(text.substr(at + key.size() + 3));
  };
  const double alpha = number("alpha"), sigma = number("alpha_sigma");
  EXPECT_NEAR(alpha, -0.05, 4 * sigma);
  EXPECT_GT(sigma, 0);

  // The default studio with the bench's file in its out/: estimate uses it.
  const std::filesystem::path dir = scratch / "studio_alpha";
  r = RunCli("simulate " + scenarios + "/default.yaml --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::filesystem::create_directories(dir / "out");
  std::filesystem::copy_file(file, dir / "out" / "radiometric.yaml");
  r = RunCli("estimate " + dir.string() + " --truth-poses");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("from " + (dir / "out" / "radiometric.yaml").string()), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("radiometric_alpha is not measured"), std::string::npos) << r.err;
}

// A number JSON allows but a double cannot hold (a damaged lights.json: 1e999) is bad input, not a bug: export and
// report exit 2 with one line naming the file and the field (it was nlohmann's out_of_range, "internal error",
// exit 3). The file: a minimal lights.json whose second light has k1 = 1e999.
TEST(LightsCli, ANumberOutOfRangeInLightsJsonIsOneLineAndExit2) {
  const std::filesystem::path dir = testing::ScratchDir() / "overflow";
  std::filesystem::create_directories(dir / "out");
  {
    std::ofstream out(dir / "out" / "lights.json");
    out << "{\"format\": \"lightcap.lights/1\", \"lights\": [{\"id\": \"light_0\", \"k1\": -0.5},\n"
        << "  {\"id\": \"light_1\", \"position_m\": [1, 2, 3], \"k1\": 1e999}]}\n";
  }
  const std::string want = "lightcap: " + (dir / "out" / "lights.json").string() +
                           ": lights[1].k1: number out of range (a double holds up to about 1.8e308)\n";
  for (const char* command : {"export ", "report "}) {
    const RunResult r = RunCli(command + dir.string());
    EXPECT_EQ(r.exit_code, 2) << command << r.err;
    EXPECT_EQ(r.err, want) << command;
  }
}

}  // namespace
}  // namespace lightcap
