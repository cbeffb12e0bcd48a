// The whole pipeline at image level, each stage a `lightcap` process on rendered images: the acceptance
// test of light estimation (docs/lights.md "Accuracy").
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "common/session/probe_files.h"
#include "common/session/session_folder.h"
#include "common/session/truth.h"
#include "sim/scenario.h"
#include "sim/session_writer.h"
#include "tests/host/lights/lights_session.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

lightcap::testing::CommandResult RunCli(const std::string& args) {
  return lightcap::testing::RunCommand(std::string(LIGHTCAP_CLI_PATH) + " " + args);
}

// The default studio (sim/scenarios/default.yaml, its noise: witness sensor noise read σ 1.5 DN + shot, probe read
// σ 2e-5) rendered as images, with two changes that keep the test at a few minutes and change no bar:
//  * the probe at half resolution (3000 × 2000, f 580 px): the lamps' discs are still 30-40 px across, and the
//    light errors are dominated by the poses, not the centroids;
//  * 40 calibration views instead of 160 (a view every 2 s of the same 80 s wave): the witnesses' poses are
//    ≈ 2× less exact (docs/calibration.md: σ ∝ 1/√views), which the calibration's covariance carries to the
//    registration and to the lights' σs, so the 4σ checks still say what the noise allows.
// calibrate finds the pattern in the witness and principal images, handeye in the probe's hand-eye images,
// register takes the markers from the session log (the edge's detector is issue 7), blobs detects the lamps in the
// HDR probe images, estimate matches, triangulates and fits them, compare prints the paper's table.
TEST(LightsImagePipeline, EveryLampWithinTheBarsFromRenderedImages) {
  sim::Scenario scenario = sim::LoadScenario(lightcap::testing::SourceDir() / "sim" / "scenarios" / "default.yaml");
  for (StudioCamera& c : scenario.studio.cameras)  // the probe at half resolution (3000 × 2000)
    if (c.role == CameraRole::kProbe) c.intrinsics = DownscaledIntrinsics(c.intrinsics, 2);
  scenario.calibration.generate->count = 40;
  scenario.calibration.view_interval_s = 2.0;
  const std::filesystem::path dir = lightcap::testing::ScratchDir() / "session";
  sim::SimulationOptions options;
  options.level = session::SimulationLevel::kImages;
  sim::WriteSession(scenario, options, dir);
  const session::SessionPaths paths(dir);
  ASSERT_FALSE(std::filesystem::exists(paths.BlobsYaml())) << "images level: blobs come from the images";

  for (const std::string step : {"calibrate", "handeye", "register", "blobs", "estimate"}) {
    const lightcap::testing::CommandResult r = RunCli(step + " " + dir.string());
    ASSERT_EQ(r.exit_code, 0) << step << "\n" << r.out << r.err;
    std::printf("lightcap %s: %s", step.c_str(), r.out.substr(r.out.rfind('\n', r.out.size() - 2) + 1).c_str());
  }
  const lightcap::testing::CommandResult r = RunCli("compare " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("found 4 of 4 lamps seen by >= 2 probes, 0 missed, 0 false lights"), std::string::npos)
      << r.out;
  std::printf("%s", r.out.c_str());

  // Every blob detected in the images belongs to a lamp: as many as the probes see, less those the detector
  // rejects by design (cut by the image circle, or under 5 stops above the background at the edge of a beam).
  const session::ProbeBlobs blobs = session::ReadProbeBlobs(paths.OutBlobsYaml());
  const session::Truth truth = session::ReadTruth(paths.TruthYaml());
  std::size_t detected = 0, seen = 0;
  for (const session::ProbeBlobList& p : blobs.probes) detected += p.blobs.size();
  for (const session::TruthProbe& p : truth.probes) seen += p.lamps_seen.size();
  std::printf("%zu blobs detected, %zu lamp views in the truth\n", detected, seen);
  EXPECT_LE(detected, seen);
  EXPECT_GE(detected, seen - seen / 20);  // at most 5 % rejected near the image circle or the beam's edge

  lights::testing::ExpectLightsMatchTruth(paths.OutDir() / "lights.json", truth);
  std::filesystem::remove_all(dir.parent_path());
}

}  // namespace
}  // namespace lightcap
