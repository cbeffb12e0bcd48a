// lightcap blobs on a simulated session whose probes were also shot as LDR brackets: the blobs measured in the
// merged brackets against those of the session's linear HDR files (the rendered radiance).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "common/session/probe_files.h"
#include "common/session/session_folder.h"
#include "sim/scenario.h"
#include "sim/session_writer.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

lightcap::testing::CommandResult RunCli(const std::string& args) {
  return lightcap::testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " " + args);
}

// The default studio, 4 probes, the probe camera at half resolution, no hand-eye phase, 4 calibration views
// (not used here), noise off (the merge's quantisation is what is measured; HdrMerge's tests add bracket noise);
// the probes shot as 8-bit sRGB brackets 2 stops apart from 1 s to 4096 s (the lamps' pixel values, ≲ 0.5,
// unclipped at 1 s; the background, 1e-4, at x ≈ 0.4 in the longest). Every blob of the HDR files is found in the
// merged brackets, at the same place (≤ 0.05 px) and with B within 1 % (the bar; HdrMerge's tests: ≤ 0.85 %
// per pixel, and a blob's sum averages its pixels' rounding errors; measured ≤ 0.67 %, the dimmest views at the
// beams' edges).
TEST(BlobsFromBrackets, MergedBracketsGiveTheBlobsOfTheLinearImages) {
  sim::Scenario s = sim::LoadScenario(lightcap::testing::SourceDir() / "sim" / "scenarios" / "default.yaml");
  s.probing->path->count = 4;
  s.calibration.generate->count = 4;
  s.hand_eye.reset();
  s.noise = sim::NoiseSpec{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, {}};
  for (StudioCamera& c : s.studio.cameras)  // the probe at half resolution (3000 × 2000)
    if (c.role == CameraRole::kProbe) c.intrinsics = DownscaledIntrinsics(c.intrinsics, 2);
  s.probe_exposure.exposure_times_s = {1, 4, 16, 64, 256, 1024, 4096};
  s.probe_exposure.hdr_format = sim::HdrFormat::kOpenExr;  // lossless: the reference is the rendered radiance
  const std::filesystem::path dir = lightcap::testing::ScratchDir() / "session";
  sim::SimulationOptions options;
  options.level = session::SimulationLevel::kImages;
  sim::WriteSession(s, options, dir);
  const session::SessionPaths paths(dir);
  ASSERT_TRUE(std::filesystem::exists(paths.ProbeResponseYaml()));

  lightcap::testing::CommandResult r = RunCli("blobs " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunCli("blobs " + dir.string() + " --from-brackets --out " + (dir / "out" / "merged.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const session::ProbeBlobs hdr = session::ReadProbeBlobs(paths.OutBlobsYaml());
  const session::ProbeBlobs merged = session::ReadProbeBlobs(dir / "out" / "merged.yaml");
  ASSERT_EQ(hdr.probes.size(), merged.probes.size());
  int compared = 0;
  double worst_b = 0, worst_c = 0;
  for (std::size_t p = 0; p < hdr.probes.size(); ++p) {
    ASSERT_EQ(hdr.probes[p].blobs.size(), merged.probes[p].blobs.size()) << "probe " << p;
    for (std::size_t k = 0; k < hdr.probes[p].blobs.size(); ++k) {
      const session::ProbeBlob& a = hdr.probes[p].blobs[k];
      const session::ProbeBlob& b = merged.probes[p].blobs[k];
      worst_c = std::max(worst_c, (a.centroid_px - b.centroid_px).norm());
      worst_b = std::max(worst_b, std::abs(b.brightness_sum / a.brightness_sum - 1));
      EXPECT_LT((a.centroid_px - b.centroid_px).norm(), 0.05) << "probe " << p << " blob " << k;
      EXPECT_NEAR(b.brightness_sum, a.brightness_sum, 0.01 * a.brightness_sum) << "probe " << p << " blob " << k;
      EXPECT_FALSE(b.saturated);
      ++compared;
    }
  }
  std::printf("%d blobs: centroids within %.4f px, B within %.3f %%\n", compared, worst_c, 100 * worst_b);
  EXPECT_GE(compared, 8);

  // Without the response, merging is bad input naming the file.
  std::filesystem::remove(paths.ProbeResponseYaml());
  r = RunCli("blobs " + dir.string() + " --from-brackets --out " + (dir / "out" / "x.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("response.yaml: no probe camera response"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir.parent_path());
}

}  // namespace
}  // namespace lightcap
