// Direction and fall-off: noise-free scenes recovered to rounding, the closed-form start, σ propagation of the
// beam angle against finite differences, and the photometric scale.
#include <gtest/gtest.h>

#include <cmath>

#include "common/base/error.h"
#include "host/lights/falloff_fit.h"
#include "host/lights/light_estimator.h"
#include "host/lights/synthetic_lights.h"

namespace lightcap::lights {
namespace {

SyntheticSceneOptions NoiseFree() {
  SyntheticSceneOptions o;
  o.centroid_sigma_px = 0;
  o.brightness_sigma_rel = 0;
  return o;
}

// Noise-free blobs: position, direction, k1, k2 to ~1e-9 relative (the solver's tolerances are 1e-12…1e-14; the
// unprojection converges to 1e-10 px, ~1e-13 rad). σs must still be given (> 0) for the whitening.
TEST(LightsFalloff, NoiseFreeSceneRecoveredToRounding) {
  const SyntheticLightScene s = MakeSyntheticLightScene(NoiseFree());
  EstimateOptions opt;
  opt.centroid_sigma_px = 0.1;
  const LightEstimates e = EstimateLights(s.camera, s.views, s.blobs, s.alpha, opt);
  ASSERT_EQ(e.lights.size(), s.lamps.size());
  int checked = 0;
  for (const SyntheticLamp& lamp : s.lamps) {
    const LightEstimate* l = nullptr;
    for (const LightEstimate& c : e.lights)
      if ((c.triangulation.position_m - lamp.position_m).norm() < 0.01) l = &c;
    ASSERT_NE(l, nullptr);
    EXPECT_LT((l->triangulation.position_m - lamp.position_m).norm(), 1e-8);
    // A lamp seen by fewer probes than the fall-off needs (6) is degenerate, and said so.
    if (l->triangulation.rays.size() < 6) {
      EXPECT_EQ(l->status, FalloffStatus::kDegenerate);
      continue;
    }
    ++checked;
    ASSERT_TRUE(l->falloff.has_estimate);
    EXPECT_LT((l->triangulation.position_m - lamp.position_m).norm(), 1e-8);
    EXPECT_LT((l->falloff.direction - lamp.direction).norm(), 1e-8);
    EXPECT_NEAR(l->falloff.k2 / lamp.k2, 1.0, 1e-8);
    EXPECT_NEAR(l->falloff.k1 / lamp.k1, 1.0, 1e-8);
    EXPECT_LT(l->falloff.chi2, 1e-6);  // zero residuals, up to rounding
  }
  EXPECT_GE(checked, 3);
}

// ∂beam/∂(k1, k2) of BeamAngleSigmaRad against central differences of BeamAngleRad.
TEST(LightsFalloff, BeamAngleSigmaIsTheFirstOrderPropagation) {
  FalloffResult f;
  f.k1 = -2000.0;
  f.k2 = 1500.0;
  f.k_covariance << 400.0, -30.0, -30.0, 25.0;
  const double h1 = 1e-3, h2 = 1e-3;
  FalloffResult a = f, b = f;
  a.k1 += h1;
  b.k1 -= h1;
  const double g1 = (a.BeamAngleRad() - b.BeamAngleRad()) / (2 * h1);
  a = f;
  b = f;
  a.k2 += h2;
  b.k2 -= h2;
  const double g2 = (a.BeamAngleRad() - b.BeamAngleRad()) / (2 * h2);
  const Eigen::Vector2d g(g1, g2);
  EXPECT_NEAR(f.BeamAngleSigmaRad(), std::sqrt(g.dot(f.k_covariance * g)), 1e-9);
  EXPECT_NEAR(f.BeamAngleRad(), std::sqrt(2.0) * f.CutoffHalfAngleRad(), 1e-15);
}

// One lux reading E at d on the axis of a light makes its intensity E·d² cd, and the others scale with k2.
TEST(LightsFalloff, PhotometricScaleFromOneLuxReading) {
  const SyntheticLightScene s = MakeSyntheticLightScene(SyntheticSceneOptions{});
  EstimateOptions opt;
  LightEstimates plain = EstimateLights(s.camera, s.views, s.blobs, s.alpha, opt);
  ASSERT_GE(plain.lights.size(), 2u);
  EXPECT_FALSE(plain.lights[0].intensity_cd.has_value());
  opt.photometric = PhotometricReading{120.0, 3.0, plain.lights[1].id};
  const LightEstimates e = EstimateLights(s.camera, s.views, s.blobs, s.alpha, opt);
  ASSERT_TRUE(e.photometric.has_value());
  ASSERT_TRUE(e.lights[1].intensity_cd.has_value());
  EXPECT_NEAR(*e.lights[1].intensity_cd, 120.0 * 9.0, 1e-9);
  EXPECT_NEAR(*e.lights[0].intensity_cd / *e.lights[1].intensity_cd, e.lights[0].falloff.k2 / e.lights[1].falloff.k2,
              1e-12);
  EXPECT_GT(*e.lights[0].intensity_sigma_cd, 0.0);
  opt.photometric->light_id = "L99";
  EXPECT_THROW(EstimateLights(s.camera, s.views, s.blobs, s.alpha, opt), lightcap::InputError);
  opt.photometric->light_id = "";
  EXPECT_THROW(EstimateLights(s.camera, s.views, s.blobs, s.alpha, opt), lightcap::InputError);  // several lights
}

}  // namespace
}  // namespace lightcap::lights
