// The radiometric calibration of α (DESIGN §2.4): the weighted fit against synthetic samples over seeds, its
// refusals, and the simulated lens bench (sim/scenarios/radiometric.yaml) against the simulator's α.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "host/lights/radiometric.h"
#include "tests/host/lights/lights_session.h"
#include "tests/testing/test_support.h"

namespace lightcap::lights {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Samples of y = I·(αθ² + 1)/d² with relative noise σ_rel, at θ = 0…90° and distances 1.5–2.5 m.
std::vector<RadiometricSample> Synthetic(double alpha, double sigma_rel, std::mt19937_64& rng, int n = 40) {
  std::normal_distribution<double> noise(0.0, sigma_rel);
  std::vector<RadiometricSample> out;
  for (int i = 0; i < n; ++i) {
    RadiometricSample s;
    s.probe_index = i;
    s.theta_rad = 90.0 * kDeg * i / (n - 1);
    s.distance_m = 1.5 + (i % 5) * 0.25;
    s.brightness_sum = 1000.0 * (alpha * s.theta_rad * s.theta_rad + 1) / (s.distance_m * s.distance_m) *
                       (1 + noise(rng));
    out.push_back(s);
  }
  return out;
}

// Over 50 noise seeds the standardised α errors (α̂ − α)/σ̂ have mean square ≈ 1: Σ z² is χ²(50), within its
// central 99.8 % band [24.7, 86.7] (Wilson–Hilferty) when the reported σ is right; and every χ² of the fit is in
// the band of χ²(n − 2).
TEST(RadiometricFit, RecoversAlphaWithAConsistentSigma) {
  std::mt19937_64 rng(7);
  double sum_z2 = 0;
  for (int seed = 0; seed < 50; ++seed) {
    const RadiometricFit fit = FitRadiometricAlpha(Synthetic(-0.05, 0.01, rng), 0.01);
    ASSERT_TRUE(fit.ok) << fit.problem;
    EXPECT_EQ(fit.dof, 38);
    EXPECT_LT(fit.chi2, 70.7);  // 99.99 % point of χ²(38)
    const double z = (fit.alpha + 0.05) / fit.alpha_sigma;
    sum_z2 += z * z;
    EXPECT_NEAR(fit.intensity, 1000.0, 5 * fit.intensity_sigma);
  }
  std::printf("sum of z^2 over 50 seeds: %.1f (band [24.7, 86.7])\n", sum_z2);
  EXPECT_GT(sum_z2, 24.7);
  EXPECT_LT(sum_z2, 86.7);
}

TEST(RadiometricFit, RefusesTooFewSamplesAndANarrowRangeOfTheta) {
  std::mt19937_64 rng(3);
  std::vector<RadiometricSample> few = Synthetic(-0.05, 0.01, rng, 5);
  RadiometricFit fit = FitRadiometricAlpha(few, 0.01);
  EXPECT_FALSE(fit.ok);
  EXPECT_EQ(fit.problem, "5 samples of the lamp, need 6");
  std::vector<RadiometricSample> narrow = Synthetic(-0.05, 0.01, rng);
  for (RadiometricSample& s : narrow) s.theta_rad *= 0.2;  // 0–18°
  fit = FitRadiometricAlpha(narrow, 0.01);
  EXPECT_FALSE(fit.ok);
  EXPECT_NE(fit.problem.find("need 30.0° or more"), std::string::npos) << fit.problem;
  std::vector<RadiometricSample> bad = Synthetic(-0.05, 0.01, rng);
  bad[3].brightness_sum = std::nan("");
  fit = FitRadiometricAlpha(bad, 0.01);
  EXPECT_FALSE(fit.ok);
  EXPECT_EQ(fit.problem, "probe 3: sample not finite or brightness not > 0");
  EXPECT_TRUE(std::isfinite(fit.alpha) && std::isfinite(fit.alpha_sigma));
}

// The simulated lens bench: 145 captures of one lamp at θ = 0…90°, brightness noise 1 %, centroid noise 0.1 px, true
// poses. Every capture gives its sample (the lamp's blob is the only one); α within 4σ of the simulator's −0.05; its
// σ what the design gives, σ_rel / (sd(θ²)·√n) ≈ 0.01 / (0.72·√145) ≈ 1.2e-3, within a factor 2 (the fit's σ is
// the exact propagation of this approximation); and the written file reads back.
TEST(RadiometricBench, SimulatedBenchGivesTheSimulatorsAlpha) {
  testing::ScopedLightsSession scoped(testing::MakeLightsSession("radiometric.yaml", 1, "radiometric"));
  const testing::LightsSession& s = scoped.session;
  EXPECT_FALSE(s.studio.radiometric_alpha.has_value()) << "the bench's studio.yaml must leave alpha to be measured";
  ASSERT_EQ(s.truth.lamps.size(), 1u);
  const std::vector<BlobRay> rays = BuildRays(s.probe_camera, s.truth_views, s.blobs, 0.1);
  int saturated = -1;
  const std::vector<RadiometricSample> samples =
      CollectRadiometricSamples(rays, s.truth_views, s.truth.lamps[0].position_m, {}, &saturated);
  EXPECT_EQ(saturated, 0);
  EXPECT_EQ(samples.size(), s.truth_views.size());
  const RadiometricFit fit = FitRadiometricAlpha(samples, 0.01);
  ASSERT_TRUE(fit.ok) << fit.problem;
  std::printf("bench: alpha %.5f (sigma %.5f, truth %.3f), chi2 %.1f / dof %d, theta %.1f-%.1f deg\n", fit.alpha,
              fit.alpha_sigma, s.truth.radiometric_alpha, fit.chi2, fit.dof, fit.theta_min_rad / kDeg,
              fit.theta_max_rad / kDeg);
  EXPECT_NEAR(fit.alpha, s.truth.radiometric_alpha, 4 * fit.alpha_sigma);
  double m = 0, m2 = 0;
  for (const RadiometricSample& x : samples) {
    m += x.theta_rad * x.theta_rad / samples.size();
    m2 += std::pow(x.theta_rad, 4) / samples.size();
  }
  const double expected_sigma = 0.01 / (std::sqrt(m2 - m * m) * std::sqrt(double(samples.size())));
  EXPECT_GT(fit.alpha_sigma, 0.5 * expected_sigma);
  EXPECT_LT(fit.alpha_sigma, 2.0 * expected_sigma);
  EXPECT_LT(fit.chi2, fit.dof + 5 * std::sqrt(2.0 * fit.dof));
  const std::filesystem::path file = s.dir / "out" / kRadiometricFile;
  WriteRadiometricFile(fit, "probe", file);
  const RadiometricAlpha back = ReadRadiometricFile(file);
  EXPECT_EQ(back.camera_id, "probe");
  EXPECT_EQ(back.alpha, fit.alpha);  // %.17g round-trips
  EXPECT_EQ(back.alpha_sigma, fit.alpha_sigma);
}

}  // namespace
}  // namespace lightcap::lights
