// Tests of host/probe/response_recovery: Debevec & Malik recovery (OpenCV photo) from brackets the simulator
// exposed with its known sRGB response (sim/render/bracket.h), against that curve, and the merge with the
// recovered curve against the rendered radiance; `lightcap probe response` end to end.
#include "host/probe/response_recovery.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/camera/camera_model.h"
#include "common/camera/kannala_brandt.h"
#include "common/session/probe_files.h"
#include "common/session/response_file.h"
#include "sim/render/bracket.h"
#include "host/lights/synthetic_lights.h"
#include "sim/render/probe_renderer.h"
#include "tests/host/probe/two_lamp_probe.h"
#include "tests/testing/test_support.h"

namespace lightcap::probe {
namespace {

// The default probe lens at an eighth of its resolution (750 × 500), looking straight up.
CameraIntrinsics Probe() { return test_scene::Probe(8); }

// The two lamps of hdr_merge_test over a studio from 2.5e-4 (floor) to 2e-3 (zenith).
cv::Mat Radiance() {
  static const cv::Mat r = [] {
    sim::ProbeEnvironment env;
    // A bright grid, a dark floor: 3 stops, more than a bracket step, as a studio has (a background within one
    // stop would leave half of every 2-stop step of the curve to the lamps' edges). A little colour too.
    env.zenith_rgb = Eigen::Vector3d(2e-3, 1.8e-3, 1.6e-3);
    env.horizon_rgb = Eigen::Vector3d::Constant(0.6e-3);
    env.floor_rgb = Eigen::Vector3d(2.5e-4, 3e-4, 3.5e-4);
    std::vector<sim::ProbeLampStats> stats;
    return test_scene::TwoLampRadiance(Probe(), env, &stats);
  }();
  return r;
}

// 8-bit sRGB brackets 2 stops apart, 1/100 s … 2621 s (every pixel at x ≥ 1/4 in one of them), noise off.
std::vector<Exposure> Brackets(const sim::CameraResponse& r) {
  std::vector<Exposure> e;
  for (int k = 0; k < 10; ++k) {
    const double t = 0.01 * std::pow(4.0, k);
    e.push_back({sim::ExposeBracket(Radiance(), t, r, {}, 10 + k), t});
  }
  return e;
}

// ln(x_hi/x_lo) of DN z under the simulator's response: the relative width of the exposures that quantise to z.
double LogWidth(const sim::CameraResponse& r, int z) {
  double lo = 0, hi = 0;
  sim::ExposureIntervalOfDn(r, z, &lo, &hi);
  return std::log(hi / lo);
}

const RecoveredResponse& Recovered() {
  static const RecoveredResponse r = RecoverResponseDebevec({Brackets(sim::CameraResponse{})});
  return r;
}

// The recovered curve, normalised at mid-grey (Debevec's is known up to scale), against the simulator's.
// The bound, per DN z: Debevec's g(z) is a weighted mean of ln(E·t) over the sample exposures that quantised to z,
// all inside z's interval [x_lo, x_hi), and the truth's representative is inside it too, so the two differ by at
// most that interval's log width; the normalisation at z = 128 adds 128's width. The smoothness term and the
// clipped/black observations (which OpenCV still weights 1) can break it, so it is checked where the data decide:
// z ∈ [8, 254] (below 8 the sRGB toe is a few samples' worth; 255 is the clip, set from 254 by construction).
TEST(ResponseRecovery, DebevecCurveMatchesTheSimulatorsWithinQuantisation) {
  const sim::CameraResponse srgb;
  const RecoveredResponse& r = Recovered();
  const std::vector<double>& x = r.table.exposure_of_dn;
  ASSERT_EQ(x.size(), 256u);
  const double w128 = LogWidth(srgb, 128);
  double worst = 0, worst_rel_bound = 0;
  int worst_z = 0;
  for (int z = 8; z <= 254; ++z) {
    const double e = std::log((x[z] / x[128]) / (sim::ExposureOfDn(srgb, z) / sim::ExposureOfDn(srgb, 128)));
    const double bound = LogWidth(srgb, z) + w128;
    EXPECT_LE(std::abs(e), bound) << "DN " << z;
    if (std::abs(e) > worst) {
      worst = std::abs(e);
      worst_z = z;
    }
    worst_rel_bound = std::max(worst_rel_bound, std::abs(e) / bound);
  }
  std::printf(
      "%d samples, %d exposures: worst |ln ratio| %.4f at DN %d (%.0f %% of its bound); channels agree "
      "within %.4f stop\n",
      r.samples_used, r.exposures, worst, worst_z, 100 * worst_rel_bound, r.channel_spread_stops);
  for (int z = 1; z < 256; ++z) EXPECT_GE(x[z], x[z - 1]) << "non-decreasing at DN " << z;
  EXPECT_EQ(x[0], 0.0);
  EXPECT_EQ(x[255], 1.0);
  // One tone curve for the three channels (the sim applies the same f to each): each channel's curve obeys the same
  // per-DN bound, so it departs from their mean by at most that bound, largest at the range's low end (DN 16).
  EXPECT_LE(r.channel_spread_stops, (LogWidth(srgb, 16) + w128) / std::log(2.0));
}

// Merging with the recovered curve: the radiance up to Debevec's unknown scale (divided out with the median
// ratio) within a bound from the curve's and the merge's own errors. The merge's weights put a pixel's estimate
// on its exposures at x ≥ 1/4, i.e. DN ≥ 137 in sRGB, where the previous test bounds the curve by the interval
// widths at z and at 128 (≤ 1.6 % + 1.7 %), and the known-curve merge's rounding adds ≤ 0.8 % (hdr_merge_test):
// 4.1 % in all. The scale itself: the recovered clip (x = 1) and the simulator's (x ≈ 0.9965, the threshold of
// DN 255) agree to the same curve error.
TEST(ResponseRecovery, MergeWithTheRecoveredCurveReproducesTheRadiance) {
  const sim::CameraResponse srgb;
  const HdrMerge m = MergeBrackets(Brackets(srgb), Recovered().table);
  const cv::Mat truth = Radiance();
  std::vector<double> ratios;
  for (int y = 0; y < truth.rows; ++y)
    for (int i = 0; i < 3 * truth.cols; ++i)
      if (truth.ptr<float>(y)[i] > 0) ratios.push_back(truth.ptr<float>(y)[i] / m.radiance.ptr<float>(y)[i]);
  ASSERT_GT(ratios.size(), 1000u);
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  const double scale = ratios[ratios.size() / 2];
  double worst = 0, sum2 = 0;
  long n = 0;
  for (int y = 0; y < truth.rows; ++y) {
    for (int i = 0; i < 3 * truth.cols; ++i) {
      const double t = truth.ptr<float>(y)[i];
      if (!(t > 0)) continue;
      const double v = m.radiance.ptr<float>(y)[i];
      ASSERT_TRUE(std::isfinite(v));
      const double e = std::abs(scale * v / t - 1);
      worst = std::max(worst, e);
      sum2 += e * e;
      ++n;
    }
  }
  const double bound = std::exp(LogWidth(srgb, 137) + LogWidth(srgb, 128)) - 1 + 0.008;
  double clip_lo = 0, clip_hi = 0;
  sim::ExposureIntervalOfDn(srgb, 255, &clip_lo, &clip_hi);
  std::printf("merge with the recovered curve: scale %.4f (clip %.4f), worst %.3f %%, RMS %.3f %% (bound %.2f %%)\n",
              scale, clip_lo, 100 * worst, 100 * std::sqrt(sum2 / n), 100 * bound);
  EXPECT_LT(worst, bound);
  EXPECT_NEAR(scale, 1.0, bound);
  EXPECT_EQ(m.clipped_everywhere, 0);
}

TEST(ResponseRecovery, BadInputIsRefusedWithAReason) {
  const cv::Mat a(40, 40, CV_8UC3, cv::Scalar::all(100)), b(40, 40, CV_8UC3, cv::Scalar::all(200));
  const auto message = [](const std::vector<std::vector<Exposure>>& captures) -> std::string {
    try {
      RecoverResponseDebevec(captures);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(message({}), "no bracketed capture to recover the response from");
  EXPECT_NE(message({{{a, 0.01}, {b, 0.01}}}).find("at least 2 different exposure times"), std::string::npos);
  EXPECT_NE(message({{{a, 0.01}, {b, 0.04}}, {{a, 0.01}, {b, 0.08}}}).find("all need the same bracket"),
            std::string::npos);
  EXPECT_NE(message({{{cv::Mat(40, 40, CV_16UC3, cv::Scalar::all(9)), 0.01}, {b, 0.04}}}).find("not an 8-bit"),
            std::string::npos);
  // A flat grey card: every pixel the same, far too few distinct samples for 256 unknowns.
  EXPECT_NE(message({{{a, 0.01}, {b, 0.04}}}).find("Debevec needs samples x (exposures - 1) > 255"), std::string::npos);
}

// `lightcap probe response` on a session whose captures.yaml names PNG brackets: probes/response.yaml with
// source recovered, the table the library gives.
TEST(ResponseRecovery, ResponseCommandWritesRecoveredResponseYaml) {
  const std::filesystem::path session = lightcap::testing::ScratchDir() / "session";
  std::filesystem::create_directories(session / "probes");
  session::ProbeCaptures caps;
  caps.camera_id = "probe";
  session::ProbeCapture c;
  const std::vector<Exposure> brackets = Brackets(sim::CameraResponse{});
  for (std::size_t k = 0; k < brackets.size(); ++k) {
    const std::string file = "probes/probe_0000_b" + std::to_string(k) + ".png";
    ASSERT_TRUE(cv::imwrite((session / file).string(), brackets[k].image));
    c.brackets.push_back({file, brackets[k].time_s});
  }
  caps.captures.push_back(c);
  session::WriteProbeCaptures(caps, session / "probes" / "captures.yaml");
  const lightcap::testing::CommandResult r = lightcap::testing::RunCommand(
      std::string(LIGHTCAP_CLI_PATH) + " probe response --session '" + session.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("recovered the response from 1 captures x 10 exposures"), std::string::npos) << r.out;
  const session::ProbeResponse file = session::ReadProbeResponse(session / "probes" / "response.yaml");
  EXPECT_EQ(file.source, "recovered");
  EXPECT_EQ(file.camera_id, "probe");
  EXPECT_EQ(file.bits, 8);
  ASSERT_EQ(file.exposure_of_dn.size(), 256u);
  for (int z = 0; z < 256; ++z) EXPECT_NEAR(file.exposure_of_dn[z], Recovered().table.exposure_of_dn[z], 1e-9) << z;

  // No brackets to recover from: one line, exit 2.
  caps.captures[0].brackets.resize(1);
  session::WriteProbeCaptures(caps, session / "probes" / "captures.yaml");
  const lightcap::testing::CommandResult none = lightcap::testing::RunCommand(
      std::string(LIGHTCAP_CLI_PATH) + " probe response --session '" + session.string() + "'");
  EXPECT_EQ(none.exit_code, 2) << none.err;
  EXPECT_NE(none.err.find("no capture with a bracket of 2 or more exposures"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace lightcap::probe
