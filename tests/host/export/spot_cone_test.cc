// Tests of host/export/spot_cone: the glTF attenuation formula and the cone fit of the quadratic fall-off.
#include "host/export/spot_cone.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace lightcap::exporter {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// ∫₀^{π/2} (a − f)² sin φ dφ by a fine midpoint rule, independent of the fit's own sampling.
double Cost(double inner, double outer, double cutoff) {
  const int n = 20000;
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    const double phi = (k + 0.5) * (std::numbers::pi / 2) / n;
    const double d = GltfSpotAttenuation(phi, inner, outer) - QuadraticFalloff(phi, cutoff);
    sum += d * d * std::sin(phi);
  }
  return sum * (std::numbers::pi / 2) / n;
}

TEST(SpotCone, AttenuationIsTheExtensionsFormula) {
  EXPECT_DOUBLE_EQ(GltfSpotAttenuation(0.0, 10 * kDeg, 30 * kDeg), 1.0);
  EXPECT_DOUBLE_EQ(GltfSpotAttenuation(10 * kDeg, 10 * kDeg, 30 * kDeg), 1.0);
  EXPECT_DOUBLE_EQ(GltfSpotAttenuation(30 * kDeg, 10 * kDeg, 30 * kDeg), 0.0);
  const double t = (std::cos(20 * kDeg) - std::cos(30 * kDeg)) / (std::cos(10 * kDeg) - std::cos(30 * kDeg));
  EXPECT_NEAR(GltfSpotAttenuation(20 * kDeg, 10 * kDeg, 30 * kDeg), t * t, 1e-15);
  EXPECT_DOUBLE_EQ(QuadraticFalloff(0.0, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(QuadraticFalloff(0.25, 0.5), 0.75);
  EXPECT_DOUBLE_EQ(QuadraticFalloff(0.6, 0.5), 0.0);
}

// For the cut-offs of real spots (20-60 deg), the fit is a minimum: no neighbour 0.1 deg away in either angle does
// better, nor does the naive cone (inner 0, outer = cut-off); its residual is a few % of the peak.
TEST(SpotCone, FitIsALocalMinimumAndBeatsTheNaiveCone) {
  for (const double cutoff_deg : {20.0, 35.4, 42.4, 60.0}) {
    const double cutoff = cutoff_deg * kDeg;
    const SpotCone c = FitSpotCone(cutoff);
    ASSERT_LT(c.inner_rad, c.outer_rad);
    ASSERT_LE(c.outer_rad, std::numbers::pi / 2);
    const double best = Cost(c.inner_rad, c.outer_rad, cutoff);
    for (const double di : {-0.1, 0.0, 0.1})
      for (const double dout : {-0.1, 0.0, 0.1}) {
        if (di == 0 && dout == 0) continue;
        EXPECT_GE(Cost(std::max(0.0, c.inner_rad + di * kDeg), c.outer_rad + dout * kDeg, cutoff), best * (1 - 1e-6))
            << cutoff_deg << " " << di << " " << dout;
      }
    EXPECT_LT(best, Cost(0.0, cutoff, cutoff)) << cutoff_deg;
    EXPECT_GT(c.rms, 0.005) << "a cone cannot be a quadratic";
    EXPECT_LT(c.rms, 0.06) << cutoff_deg;
    std::printf("cut-off %.1f deg: inner %.2f, outer %.2f deg, RMS %.2f %% of the peak\n", cutoff_deg,
                c.inner_rad / kDeg, c.outer_rad / kDeg, 100 * c.rms);
  }
}

TEST(SpotCone, CutoffBeyondNinetyDegreesKeepsOuterAtNinety) {
  const SpotCone c = FitSpotCone(120 * kDeg);
  EXPECT_LE(c.outer_rad, std::numbers::pi / 2 + 1e-12);
  EXPECT_TRUE(std::isfinite(c.rms));
  EXPECT_THROW(FitSpotCone(0.0), std::invalid_argument);
  EXPECT_THROW(FitSpotCone(NAN), std::invalid_argument);
}

}  // namespace
}  // namespace lightcap::exporter
