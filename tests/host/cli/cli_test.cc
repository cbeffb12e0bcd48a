// The lightcap CLI as a process: version, check (valid and bad studios), log dump; exit codes and one-line errors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>

#include "common/wire/envelope.h"
#include "common/wire/record_log.h"
#include "proto/lightcap/v1/session.pb.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using RunResult = lightcap::testing::CommandResult;

// Runs `lightcap ARGS` through the shell, capturing stdout and stderr separately.
RunResult RunCli(const std::string& args) {
  return lightcap::testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " " + args);
}

int CountLines(const std::string& text) {
  int lines = 0;
  for (char c : text) lines += c == '\n' ? 1 : 0;
  return lines;
}

TEST(Cli, VersionPrintsTheProjectVersion) {
  const RunResult r = RunCli("version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, std::string("lightcap ") + LIGHTCAP_VERSION + "\n");
}

TEST(Cli, UnknownCommandIsOneLineAndExitTwo) {
  const RunResult r = RunCli("calibrat");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "lightcap: unknown command 'calibrat' (lightcap --help lists the commands)\n");
}

TEST(Cli, CheckAcceptsTheExampleAndWritesACalibrationOpenCvReads) {
  const std::filesystem::path out = testing::ScratchDir() / "calibration.yaml";
  const std::string studio = (testing::SourceDir() / "docs/examples/studio.yaml").string();
  const RunResult r = RunCli("check " + studio + " --calibration-out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("studio 'stage-a' (lightcap.studio/1) is valid"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("camera w5 (witness, pinhole_brown_conrady 1920x1080): intrinsics to calibrate"),
            std::string::npos)
      << r.out;
  // Plain OpenCV reads what the CLI wrote: w0's K as in the studio file.
  cv::FileStorage fs(out.string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k;
  fs["cameras"][0]["camera_matrix"] >> k;
  EXPECT_EQ(static_cast<std::string>(fs["cameras"][0]["id"]), "w0");
  EXPECT_EQ(k.at<double>(0, 0), 1402.5);
  EXPECT_EQ(k.at<double>(1, 2), 538.7);
}

TEST(Cli, CheckOfABadStudioIsOneLineNamingFileLineAndField) {
  const std::filesystem::path bad = testing::ScratchDir() / "bad.yaml";
  std::ofstream(bad) << "format: lightcap.studio/1\n"
                        "name: x\n"
                        "cameras:\n"
                        "  - id: w0\n"
                        "    role: witness\n"
                        "    intrinsics:\n"
                        "      model: fishy\n"
                        "      image_width: 640\n"
                        "      image_height: 480\n"
                        "pattern: {kind: chessboard, rows: 6, cols: 9, spacing_m: 0.025}\n";
  const RunResult r = RunCli("check " + bad.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("lightcap: " + bad.string() + ":7: cameras[0].intrinsics.model: unknown camera model 'fishy'",
                        0),
            0u)
      << r.err;
}

TEST(Cli, CheckOfAMissingFileNamesIt) {
  const RunResult r = RunCli("check /nonexistent/studio.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/studio.yaml"), std::string::npos) << r.err;
}

TEST(Cli, LogDumpPrintsRecordsAndASummaryAndFlagsATornTail) {
  const std::filesystem::path log = testing::ScratchDir() / "features.lclog";
  {
    wire::RecordWriter writer;
    std::string why;
    ASSERT_TRUE(writer.Open(log, {}, &why)) << why;
    for (int i = 1; i <= 3; ++i) {
      v1::SessionRecord record;
      record.set_host_timestamp_ns(1000 + i);
      v1::Envelope* e = record.mutable_envelope();
      wire::FillHeader("w0", 7, static_cast<uint64_t>(i), 2000 + i, e->mutable_header());
      e->mutable_features()->add_markers()->set_color_class("red");
      ASSERT_TRUE(writer.Append(record.SerializeAsString(), &why)) << why;
    }
  }
  RunResult r = RunCli("log dump " + log.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("w0 #3 t=2003 features markers=1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 records, 0 corrupt, torn tail 0 bytes"), std::string::npos) << r.out;
  std::filesystem::resize_file(log, std::filesystem::file_size(log) - 3);
  r = RunCli("log dump " + log.string());
  EXPECT_NE(r.out.find("2 records, 0 corrupt, torn tail"), std::string::npos) << r.out;
}

// lightcap register on a simulated session: without a calibration it is bad input (exit 2, one line naming the
// file); after lightcap calibrate every probe registers (exit 0), probe_poses.yaml and the report are written, and
// a --window that takes in the rig's transits fails every probe (exit 1, one stderr line per probe naming it).
TEST(Cli, RegisterASimulatedSession) {
  const std::filesystem::path dir = testing::ScratchDir() / "session";
  const std::string scenario = (testing::SourceDir() / "sim" / "scenarios" / "default.yaml").string();
  RunResult r = RunCli("simulate " + scenario + " --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("register " + dir.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("out/calibration.yaml: no calibration (run lightcap calibrate"), std::string::npos) << r.err;
  r = RunCli("calibrate " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("register " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("registered 30 of 30 probes (0 failed) with 6 witness cameras, T_rig_cam from studio"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "probe_poses.yaml"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "registration_report" / "positions.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "registration_report" / "residuals.png"));
  r = RunCli("register " + dir.string() + " --window 2 --out " + (dir / "moving").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("lightcap: probe 12: the rig moved "), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "moving" / "probe_poses.yaml"));
  r = RunCli("register " + dir.string() + " --hand-eye " + (dir / "missing.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir.parent_path());
}

}  // namespace
}  // namespace lightcap
