// edge.yaml and CURVE key files: every mistake stops with one line naming the file, line and field; the daemon
// exits 2 with that line (process-level cases run lightcap-edge itself).
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <fstream>

#include "edge/config/edge_config.h"
#include "tests/edge/edge_process.h"
#include "tests/testing/test_support.h"

namespace lightcap::edge {
namespace {

using lightcap::testing::ErrorOf;

const std::string kGood =
    "format: lightcap.edge/1\n"
    "unit_id: w01\n"
    "source:\n"
    "  kind: pattern\n"
    "  width: 320\n"
    "  height: 240\n"
    "host:\n"
    "  endpoint: tcp://studio-host:7700\n"
    "  curve:\n"
    "    secret_key_file: keys/unit.key\n"
    "    public_key_file: keys/unit.pub\n"
    "    server_public_key_file: /etc/lightcap/keys/host.pub\n";

EdgeConfig Parse(const std::string& text) { return ParseEdgeConfig(text, "edge.yaml", "/etc/lightcap"); }

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

TEST(EdgeConfig, ReadsAGoodFileWithDefaultsAndResolvesKeyPaths) {
  const EdgeConfig c = Parse(kGood);
  EXPECT_EQ(c.unit_id, "w01");
  EXPECT_EQ(c.camera_id, "w01") << "camera_id defaults to the unit id";
  EXPECT_EQ(c.source.kind, SourceKind::kPattern);
  EXPECT_EQ(c.source.width, 320);
  EXPECT_EQ(c.mode, v1::MODE_TRACKING);
  ASSERT_TRUE(c.curve.has_value());
  EXPECT_EQ(c.curve->secret_key_file, std::filesystem::path("/etc/lightcap/keys/unit.key"));
  EXPECT_EQ(c.curve->server_public_key_file, std::filesystem::path("/etc/lightcap/keys/host.pub"));
  EXPECT_EQ(c.delivery.resend_buffer_bytes, size_t{8} << 20);
  EXPECT_EQ(c.frame_queue, 2u);
}

TEST(EdgeConfig, ThePackagedExampleIsValid) {
  const EdgeConfig c = LoadEdgeConfig(lightcap::testing::SourceDir() / "edge/packaging/edge.yaml.example");
  EXPECT_EQ(c.source.kind, SourceKind::kLibcamera);
  EXPECT_EQ(c.processor, "detector");
  EXPECT_EQ(c.detector.studio, std::filesystem::path("/etc/lightcap/studio.yaml"));
  ASSERT_TRUE(c.curve.has_value());
  EXPECT_EQ(c.curve->secret_key_file, std::filesystem::path("/etc/lightcap/keys/unit.key"));
  EXPECT_EQ(c.mode, v1::MODE_IDLE);
}

TEST(EdgeConfig, MistakesNameTheLineAndField) {
  EXPECT_EQ(ErrorOf([] { Parse(Replace(kGood, "kind: pattern", "kind: usb")); }),
            "edge.yaml:4: source.kind: unknown value 'usb' (allowed: libcamera, v4l2, files, synthetic, pattern)");
  EXPECT_EQ(ErrorOf([] { Parse(Replace(kGood, "  endpoint: tcp://studio-host:7700\n", "")); }),
            "edge.yaml:7: host.endpoint: missing required field 'endpoint'");
  EXPECT_EQ(ErrorOf([] { Parse(Replace(kGood, "tcp://studio-host:7700", "studio-host")); }),
            "edge.yaml:8: host.endpoint: expected a ZeroMQ endpoint such as tcp://studio-host:7700, got "
            "'studio-host'");
  EXPECT_EQ(ErrorOf([] { Parse(Replace(kGood, "unit_id: w01", "unit_id: w 01")); }),
            "edge.yaml:2: unit_id: 'w 01' has a character other than letters, digits, '_', '-', '.'");
  EXPECT_EQ(ErrorOf([] { Parse(Replace(kGood, "  width: 320", "  width: 321")); }),
            "edge.yaml:3: source: width and height must be even (NV12)");
  EXPECT_EQ(ErrorOf([] { Parse(Replace(kGood, "  width: 320", "  device: /dev/video0")); }).substr(0, 50),
            "edge.yaml:5: source.device: unknown field 'device'")
      << "a field of another source kind is an error, not ignored";
  EXPECT_EQ(ErrorOf([] { Parse(kGood + "heartbeat_period_s: -1\n"); }),
            "edge.yaml:13: heartbeat_period_s: must be in [0.01, 3600], got -1");
}

TEST(EdgeConfig, CurveNoneMeansPlaintextAndAnythingElseIsAnError) {
  const std::string block = kGood.substr(kGood.find("  curve:\n"));
  const std::string none = Replace(kGood, block, "  curve: none\n");
  EXPECT_FALSE(Parse(none).curve.has_value());
  EXPECT_EQ(ErrorOf([&] { Parse(Replace(kGood, block, "  curve: off\n")); }),
            "edge.yaml:9: host.curve: expected a map of key files, or 'none' (plaintext, development only)");
}

TEST(EdgeConfig, KeyFilesAreCheckedForFormatAndPermissions) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  testing::WriteKeypair(dir, "unit");
  testing::WriteKeypair(dir, "host");
  CurveKeyFiles files{dir / "unit.key", dir / "unit.pub", dir / "host.pub"};
  const CurveKeys keys = LoadCurveKeys(files);
  EXPECT_EQ(keys.secret_key.size(), 40u);
  EXPECT_NE(keys.public_key, keys.server_public_key);

  chmod(files.secret_key_file.c_str(), 0644);
  EXPECT_EQ(ErrorOf([&] { LoadCurveKeys(files); }),
            files.secret_key_file.string() + ": the secret key is accessible by group or others (chmod 600 it)");
  chmod(files.secret_key_file.c_str(), 0600);
  std::ofstream(files.server_public_key_file) << "too-short\n";
  EXPECT_EQ(ErrorOf([&] { LoadCurveKeys(files); }),
            files.server_public_key_file.string() +
                ":1: expected one 40-character Z85 CURVE key (make keys with lightcap-edge --make-keys)");
  files.public_key_file = dir / "missing.pub";
  EXPECT_EQ(ErrorOf([&] { LoadCurveKeys(files); }),
            files.public_key_file.string() + ": cannot read the CURVE key file: No such file or directory");
}

// The daemon: exit 2 and exactly one line for a bad config; exit 1 and one line when the camera is absent.
struct DaemonCase {
  const char* name;
  std::string yaml_from, yaml_to;
  int exit_code;
  std::string expected_line;  // what the single stderr line must contain
};

class DaemonConfigError : public ::testing::TestWithParam<DaemonCase> {};

TEST_P(DaemonConfigError, StopsWithOneLine) {
  const DaemonCase& c = GetParam();
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  std::string text = Replace(kGood,
                             "    secret_key_file: keys/unit.key\n    public_key_file: keys/unit.pub\n"
                             "    server_public_key_file: /etc/lightcap/keys/host.pub\n",
                             "    secret_key_file: unit.key\n    public_key_file: unit.pub\n"
                             "    server_public_key_file: host.pub\n");
  testing::WriteKeypair(dir, "unit");
  testing::WriteKeypair(dir, "host");
  if (!c.yaml_from.empty()) text = Replace(text, c.yaml_from, c.yaml_to);
  std::ofstream(dir / "edge.yaml") << text;
  if (std::string(c.name) == "secret_key_readable") chmod((dir / "unit.key").c_str(), 0640);
  const lightcap::testing::CommandResult r =
      lightcap::testing::RunCommand("LIBCAMERA_LOG_LEVELS='*:ERROR' " + testing::EmulatorPrefix() +
                                    testing::EdgeBinary() + " --config " + (dir / "edge.yaml").string());
  EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("lightcap-edge: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(c.expected_line), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, DaemonConfigError,
    ::testing::Values(
        DaemonCase{"unknown_kind", "kind: pattern", "kind: usb", 2, "edge.yaml:4: source.kind: unknown value 'usb'"},
        DaemonCase{"wrong_format", "lightcap.edge/1", "lightcap.edge/9", 2,
                   "edge.yaml:1: format: expected 'lightcap.edge/1', got 'lightcap.edge/9'"},
        DaemonCase{"secret_key_readable", "", "", 2, "unit.key: the secret key is accessible by group or others"},
        DaemonCase{"missing_folder", "kind: pattern\n  width: 320\n  height: 240",
                   "kind: files\n  path: /nonexistent/images", 1,
                   "files source: /nonexistent/images: no such folder or video file"},
        DaemonCase{"no_v4l2_device", "kind: pattern\n  width: 320\n  height: 240",
                   "kind: v4l2\n  device: /dev/video-lightcap-none", 1,
                   "v4l2 source: /dev/video-lightcap-none: No such file or directory"},
        DaemonCase{"no_camera", "kind: pattern", "kind: libcamera", 1, "no camera found"}),
    [](const ::testing::TestParamInfo<DaemonCase>& param_info) { return std::string(param_info.param.name); });

TEST(EdgeDaemon, MakeKeysWritesAKeypairThatLoads) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  const lightcap::testing::CommandResult r = lightcap::testing::RunCommand(
      testing::EmulatorPrefix() + testing::EdgeBinary() + " --make-keys " + (dir / "unit").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(stat((dir / "unit.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  testing::WriteKeypair(dir, "host");
  const CurveKeys keys = LoadCurveKeys({dir / "unit.key", dir / "unit.pub", dir / "host.pub"});
  EXPECT_EQ(keys.public_key.size(), 40u);
  const lightcap::testing::CommandResult again = lightcap::testing::RunCommand(
      testing::EmulatorPrefix() + testing::EdgeBinary() + " --make-keys " + (dir / "unit").string());
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("exists already"), std::string::npos) << again.err;
}

}  // namespace
}  // namespace lightcap::edge
