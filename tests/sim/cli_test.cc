// Tests of `lightcap simulate` as a user runs it: the built binary, exit codes, files and one-line errors.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>

#include "common/io/text_file.h"
#include "tests/sim/sim_test_support.h"

namespace lightcap::sim {
namespace {

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

CliRun RunLightcap(const std::string& args, const std::filesystem::path& scratch) {
  const std::filesystem::path out = scratch / "stdout.txt";
  const std::filesystem::path err = scratch / "stderr.txt";
  const std::string command =
      std::string("'") + LIGHTCAP_CLI_PATH + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = ReadTextFile(out);
  run.err = ReadTextFile(err);
  return run;
}

TEST(SimulateCli, WritesTheDefaultScenario) {
  const std::filesystem::path scratch = lightcap::testing::ScratchDir();
  const std::filesystem::path session = scratch / "session";
  const std::string args =
      "simulate '" + testing::DefaultScenarioPath().string() + "' --out '" + session.string() + "'";
  const CliRun run = RunLightcap(args, scratch);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.err, "");  // default.yaml is well conditioned: no warnings
  EXPECT_NE(run.out.find("probe captures: 30, lamps: 4"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("calibration views: 161"), std::string::npos) << run.out;
  for (const char* file : {"session.yaml", "studio.yaml", "log/features.lclog", "probes/captures.yaml",
                           "probes/blobs.yaml", "truth/truth.yaml"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(session / file)) << file;
  }
  EXPECT_TRUE(std::filesystem::is_directory(session / "out"));

  const CliRun again = RunLightcap(args, scratch);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_EQ(again.err, "lightcap: " + session.string() + ": output folder is not empty (use --force to replace it)\n");
  const CliRun forced = RunLightcap(args + " --force --seed 7", scratch);
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(forced.out.find("(seed 7, level features)"), std::string::npos) << forced.out;
}

TEST(SimulateCli, BadScenarioExitsWithOneLine) {
  const std::filesystem::path scratch = lightcap::testing::ScratchDir();
  std::string text = testing::kSmallScenario;
  text.replace(text.find("fps: 10"), 7, "fps: fast");
  const std::filesystem::path bad = scratch / "bad.yaml";
  std::ofstream(bad) << text;
  const CliRun run = RunLightcap("simulate '" + bad.string() + "' --out '" + (scratch / "s").string() + "'", scratch);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err, "lightcap: " + bad.string() + ":4: fps: expected a number, got 'fast'\n");
  EXPECT_FALSE(std::filesystem::exists(scratch / "s"));  // nothing written for a bad scenario

  const CliRun level = RunLightcap("simulate '" + testing::DefaultScenarioPath().string() + "' --out '" +
                                       (scratch / "t").string() + "' --level pixels",
                                   scratch);
  EXPECT_EQ(level.exit_code, 2);
  EXPECT_EQ(level.err, "lightcap: --level: unknown level 'pixels' (allowed: features, images)\n");
}

}  // namespace
}  // namespace lightcap::sim
