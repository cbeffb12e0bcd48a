// Degenerate inputs are reported, never NaN: one probe, collinear probes, a saturated blob, a lamp outside the
// fall-off model, α missing, an unprojectable centroid.
#include <gtest/gtest.h>

#include <cmath>

#include "host/lights/light_estimator.h"
#include "host/lights/lights_file.h"
#include "host/lights/synthetic_lights.h"
#include "tests/testing/test_support.h"

namespace lightcap::lights {
namespace {

// One lamp straight above the middle of the area, pointing down: every probe sees it.
SyntheticLightScene OneLamp(const SyntheticSceneOptions& o, const std::vector<Rigid3d>& poses) {
  SyntheticLightScene s;
  s.camera = SyntheticProbeCamera();
  s.alpha = o.alpha;
  SyntheticLamp lamp;
  lamp.position_m = {0.2, -0.1, 3.5};
  lamp.direction = Eigen::Vector3d(0.1, 0.05, -1).normalized();
  lamp.k2 = 2000;
  lamp.k1 = -lamp.k2 / (2.0 * std::pow(0.5 * 60 * M_PI / 180.0, 2));
  s.lamps = {lamp};
  s.true_poses = poses;
  ObserveSyntheticLamps(o, &s);
  return s;
}

std::vector<Rigid3d> GridPoses(int n) {
  return MakeSyntheticLightScene([&] {
           SyntheticSceneOptions o;
           o.num_probes = n;
           o.num_lamps = 0;
           return o;
         }())
      .true_poses;
}

// JSON text without NaN: the writer checks every number, and the text must not spell one either.
void ExpectWritable(const LightEstimates& e) {
  const std::string text = LightsJson(e, LightsFileMeta{});
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
}

TEST(LightsDegenerate, OneProbeIsASingleProbeLightNeverTriangulated) {
  const SyntheticLightScene s = OneLamp(SyntheticSceneOptions{}, {GridPoses(30)[14]});
  ASSERT_EQ(s.blobs.probes[0].blobs.size(), 1u);
  const LightEstimates e = EstimateLights(s.camera, s.views, s.blobs, s.alpha, {});
  EXPECT_TRUE(e.lights.empty());
  ASSERT_EQ(e.single_probe_lights.size(), 1u);
  const SingleProbeLight& l = e.single_probe_lights[0];
  // Its ray points at the lamp (centroid noise 0.1 px ≈ 1e-4 rad).
  const Eigen::Vector3d to_lamp = (s.lamps[0].position_m - l.origin_m).normalized();
  EXPECT_LT(std::acos(std::min(1.0, to_lamp.dot(l.direction))), 1e-3);
  ExpectWritable(e);
}

// Probes on one line (y = 0.5, the lamp off it): the position is triangulated, but the directions from the lamp to
// the probes lie on one great circle, so the beam axis across it and k1 are not both determined.
TEST(LightsDegenerate, CollinearProbesGiveAPositionAndADegenerateFalloff) {
  std::vector<Rigid3d> poses;
  for (int i = 0; i < 12; ++i)
    poses.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-2.0 + 4.0 * i / 11.0, 0.5, 1.4));
  const SyntheticLightScene s = OneLamp(SyntheticSceneOptions{}, poses);
  const LightEstimates e = EstimateLights(s.camera, s.views, s.blobs, s.alpha, {});
  ASSERT_EQ(e.lights.size(), 1u);
  const LightEstimate& l = e.lights[0];
  EXPECT_EQ(l.status, FalloffStatus::kDegenerate);
  EXPECT_FALSE(l.falloff.has_estimate);
  ASSERT_FALSE(l.problems.empty());
  EXPECT_NE(l.problems[0].find("probes on a line"), std::string::npos) << l.problems[0];
  EXPECT_LT((l.triangulation.position_m - s.lamps[0].position_m).norm(), 0.01);
  ExpectWritable(e);
  const std::string text = LightsJson(e, LightsFileMeta{});
  EXPECT_NE(text.find("\"direction\": null"), std::string::npos);
}

// Saturated blobs (B a lower bound) stay out of the fall-off fit, are counted, and do not bias it: the brightest
// probes under the beam saturate.
TEST(LightsDegenerate, SaturatedBlobsAreLeftOutOfTheFalloffAndCounted) {
  SyntheticSceneOptions o;
  o.saturation_brightness = 800.0;
  SyntheticLightScene s = OneLamp(o, GridPoses(30));
  // An 8000-unit peak: probes near the axis, ~2 m below, see B ≈ 8000/2² = 2000 > 800 and clip.
  s.lamps[0].k2 = 8000;
  s.lamps[0].k1 = -8000 / (2.0 * std::pow(0.5 * 60 * M_PI / 180.0, 2));
  ObserveSyntheticLamps(o, &s);
  int saturated = 0;
  for (const auto& p : s.blobs.probes)
    for (const auto& b : p.blobs) saturated += b.saturated ? 1 : 0;
  ASSERT_GT(saturated, 0);
  const LightEstimates e = EstimateLights(s.camera, s.views, s.blobs, s.alpha, {});
  ASSERT_EQ(e.lights.size(), 1u);
  const LightEstimate& l = e.lights[0];
  EXPECT_EQ(l.falloff.num_saturated, saturated);
  EXPECT_EQ(l.falloff.num_samples + saturated, static_cast<int>(l.triangulation.rays.size()));
  ASSERT_TRUE(l.falloff.has_estimate);
  EXPECT_EQ(l.status, FalloffStatus::kOk);
  // Within 4σ of the truth: leaving the clipped blobs out keeps the fit unbiased.
  EXPECT_LT(std::abs(l.falloff.k2 - s.lamps[0].k2), 4 * std::sqrt(l.falloff.k_covariance(1, 1)));
  ExpectWritable(e);
}

// A lamp with a cos⁸ profile instead of k1·φ² + k2: at 1 % brightness noise the χ² of the fit is far out of band,
// so the light is reported outside the model (its numbers still finite).
TEST(LightsDegenerate, LampOutsideTheModelIsReported) {
  SyntheticLightScene s = OneLamp(SyntheticSceneOptions{}, GridPoses(30));
  s.lamps[0].profile = [](double phi) { return phi < M_PI / 2 ? 2000.0 * std::pow(std::cos(phi), 8) : 0.0; };
  ObserveSyntheticLamps(SyntheticSceneOptions{}, &s);
  const LightEstimates e = EstimateLights(s.camera, s.views, s.blobs, s.alpha, {});
  ASSERT_EQ(e.lights.size(), 1u);
  EXPECT_EQ(e.lights[0].status, FalloffStatus::kOutsideModel);
  ASSERT_FALSE(e.lights[0].problems.empty());
  EXPECT_NE(e.lights[0].problems.back().find("chi2"), std::string::npos) << e.lights[0].problems.back();
  EXPECT_EQ(e.NumNotOk(), 1);
  ExpectWritable(e);
}

TEST(LightsDegenerate, MissingAlphaIsAWarningAndZero) {
  const SyntheticLightScene s = OneLamp(SyntheticSceneOptions{}, GridPoses(30));
  const LightEstimates e = EstimateLights(s.camera, s.views, s.blobs, std::nullopt, {});
  ASSERT_FALSE(e.warnings.empty());
  EXPECT_NE(e.warnings[0].find("radiometric_alpha is not measured"), std::string::npos);
  EXPECT_FALSE(e.radiometric_alpha.has_value());
  const std::string text = LightsJson(e, LightsFileMeta{});
  EXPECT_NE(text.find("\"radiometric_alpha\": null"), std::string::npos);
}

TEST(LightsDegenerate, CentroidOutsideTheLensIsAnInputErrorNamingTheBlob) {
  SyntheticLightScene s = OneLamp(SyntheticSceneOptions{}, GridPoses(30));
  ASSERT_FALSE(s.blobs.probes[2].blobs.empty());
  s.blobs.probes[2].blobs[0].centroid_px = {-50000, 10};
  EXPECT_EQ(testing::ErrorOf([&] { EstimateLights(s.camera, s.views, s.blobs, s.alpha, {}); }),
            "probe 2 blob 0 at (-50000.000000, 10.000000): outside the probe camera's Kannala-Brandt domain (no ray "
            "lands there)");
}

}  // namespace
}  // namespace lightcap::lights
