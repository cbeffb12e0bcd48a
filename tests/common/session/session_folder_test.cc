// Tests of the session folder: paths, session.yaml round trips and errors, output-folder preparation.
#include "common/session/session_folder.h"

#include <gtest/gtest.h>

#include <fstream>

#include "common/base/error.h"
#include "tests/testing/test_support.h"

namespace lightcap::session {
namespace {

using testing::ErrorOf;

TEST(SessionPaths, NamesEveryFileOfTheFormat) {
  const SessionPaths paths("/s");
  EXPECT_EQ(paths.SessionYaml(), "/s/session.yaml");
  EXPECT_EQ(paths.StudioYaml(), "/s/studio.yaml");
  EXPECT_EQ(paths.FeaturesLog(), "/s/log/features.lclog");
  EXPECT_EQ(paths.CalibImage("w3", 7), "/s/calib/images/w3/view_0007.png");
  EXPECT_EQ(paths.CapturesYaml(), "/s/probes/captures.yaml");
  EXPECT_EQ(paths.BlobsYaml(), "/s/probes/blobs.yaml");
  EXPECT_EQ(SessionPaths::RelativeProbeHdr(12), "probes/probe_0012.hdr");
  EXPECT_EQ(SessionPaths::RelativeProbeHdr(3, ".exr"), "probes/probe_0003.exr");
  EXPECT_EQ(SessionPaths::RelativeProbeBracket(3, 2), "probes/probe_0003_b2.png");
  EXPECT_EQ(SessionPaths::RelativeWitnessCapture("w0", 5), "probes/witness/w0/capture_0005.png");
  EXPECT_EQ(paths.TruthYaml(), "/s/truth/truth.yaml");
  EXPECT_EQ(paths.OutBlobsYaml(), "/s/out/blobs.yaml");
  EXPECT_EQ(IndexText(12345), "12345");
}

TEST(SessionInfo, SimulatedRoundTrip) {
  SessionInfo info;
  info.kind = SessionKind::kSimulated;
  info.name = "stage \"a\"";
  info.level = SimulationLevel::kImages;
  info.scenario = "default.yaml";
  info.seed = 18446744073709551615ull;
  info.start_time_ns = 1700000000000000000;
  info.lightcap_version = "0.1.0";
  const std::string text = SessionInfoToYaml(info);
  const SessionInfo back = ParseSessionInfo(text, "session.yaml");
  EXPECT_EQ(back.kind, SessionKind::kSimulated);
  EXPECT_EQ(back.name, info.name);
  EXPECT_EQ(back.level, SimulationLevel::kImages);
  EXPECT_EQ(back.scenario, "default.yaml");
  EXPECT_EQ(back.seed, info.seed);
  EXPECT_EQ(back.start_time_ns, info.start_time_ns);
  EXPECT_EQ(back.lightcap_version, "0.1.0");
  EXPECT_EQ(SessionInfoToYaml(back), text);
}

TEST(SessionInfo, LiveSessionsHaveNoSimulationFields) {
  SessionInfo info;
  info.kind = SessionKind::kLive;
  const SessionInfo back = ParseSessionInfo(SessionInfoToYaml(info), "session.yaml");
  EXPECT_EQ(back.kind, SessionKind::kLive);
  EXPECT_FALSE(back.level.has_value());
  EXPECT_EQ(ErrorOf([] { ParseSessionInfo("format: lightcap.session/1\nkind: live\nseed: 3\n", "s.yaml"); }),
            "s.yaml:3: seed: only for kind simulated");
}

TEST(SessionInfo, ErrorsNameFileLineAndField) {
  EXPECT_EQ(ErrorOf([] { ParseSessionInfo("format: lightcap.session/2\nkind: live\n", "s.yaml"); }),
            "s.yaml:1: format: expected 'lightcap.session/1', got 'lightcap.session/2'");
  EXPECT_EQ(ErrorOf([] { ParseSessionInfo("format: lightcap.session/1\nkind: simulated\nlevel: pixels\n", "s.yaml"); }),
            "s.yaml:3: level: unknown value 'pixels' (allowed: features, images)");
  EXPECT_EQ(ErrorOf([] {
              ParseSessionInfo("format: lightcap.session/1\nkind: simulated\nlevel: features\nscenario: a\nseed: -1\n",
                               "s.yaml");
            }),
            "s.yaml:5: seed: expected an integer, got '-1'");
}

TEST(PrepareSessionFolder, RefusesANonEmptyFolderUnlessReplacing) {
  const std::filesystem::path dir = testing::ScratchDir() / "session";
  PrepareSessionFolder(dir, false);
  EXPECT_TRUE(std::filesystem::is_directory(dir / "log"));
  EXPECT_TRUE(std::filesystem::is_directory(dir / "out"));
  std::ofstream(dir / "session.yaml") << "x";
  EXPECT_EQ(ErrorOf([&] { PrepareSessionFolder(dir, false); }),
            dir.string() + ": output folder is not empty (use --force to replace it)");
  PrepareSessionFolder(dir, true);
  EXPECT_FALSE(std::filesystem::exists(dir / "session.yaml"));
  EXPECT_TRUE(std::filesystem::is_directory(dir / "probes"));
}

}  // namespace
}  // namespace lightcap::session
