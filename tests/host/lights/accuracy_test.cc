// Accuracy on the simulated default studio at features level (4 lamps, 30 probes; centroid σ 0.1 px, brightness σ
// 1 %, α = −0.05; sim/scenarios/default.yaml): with the true probe poses and with the poses lightcap register finds.
//
// Bounds, per lamp: (1) within 4σ of the estimator's own covariance (position: Mahalanobis distance over the 3
// axes, χ²(3) = 16 is p ≈ 0.001; direction: angle ≤ 4·σ_dir where σ_dir = √trace, i.e. ≥ 5.6σ per axis; k2 and
// beam angle: |error| ≤ 4σ), so the covariance the file reports is checked, not just the estimate; and (2) the
// issue's bars — position 1 cm, direction 0.5°, beam angle 0.5°, relative k2 2 % — which the noise allows by a wide
// margin (docs/lights.md "Measured"). The χ² sum of the position errors over the lamps also stays below its
// 99.9 % quantile, so that a wildly conservative covariance (tiny χ²) is caught in the lower band too.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>

#include "host/lights/falloff_fit.h"
#include "host/lights/light_estimator.h"
#include "tests/host/lights/lights_session.h"

namespace lightcap::lights {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

const testing::LightsSession& DefaultSession() {
  static const testing::ScopedLightsSession s(testing::MakeLightsSession("default.yaml", 1, "default"));
  return s.session;
}

struct Errors {
  double chi2_position = 0;  // Σ over lamps of eᵀΣ⁻¹e
  int lamps = 0;
};

// The light nearest to each truth lamp, checked against the bounds of the header comment.
Errors ExpectAccurate(const session::Truth& truth, const LightEstimates& e) {
  Errors out;
  EXPECT_EQ(e.lights.size(), truth.lamps.size());
  for (const session::TruthLamp& lamp : truth.lamps) {
    const LightEstimate* best = nullptr;
    for (const LightEstimate& l : e.lights)
      if (best == nullptr || (l.triangulation.position_m - lamp.position_m).norm() <
                                 (best->triangulation.position_m - lamp.position_m).norm())
        best = &l;
    if (best == nullptr) {
      ADD_FAILURE() << "no light for " << lamp.id;
      continue;
    }
    const LightEstimate& l = *best;
    EXPECT_EQ(l.status, FalloffStatus::kOk) << lamp.id << ": " << (l.problems.empty() ? "" : l.problems.front());
    if (!l.falloff.has_estimate) {
      ADD_FAILURE() << lamp.id << ": no fall-off estimate";
      continue;
    }
    const Eigen::Vector3d dp = l.triangulation.position_m - lamp.position_m;
    const double m2 = dp.dot(l.triangulation.covariance.ldlt().solve(dp));
    const double dir_err =
        std::atan2(l.falloff.direction.cross(lamp.direction).norm(), l.falloff.direction.dot(lamp.direction));
    const double k2_err = l.falloff.k2 - lamp.k2;
    const double k2_sigma = std::sqrt(l.falloff.k_covariance(1, 1));
    const double beam_err = l.falloff.BeamAngleRad() - lamp.BeamAngleRad();
    const double beam_sigma = l.falloff.BeamAngleSigmaRad();
    std::printf(
        "%-7s %2zu probes: position %.3f mm (sigma %.3f mm, %.2f sigma), direction %.4f deg (sigma %.4f), "
        "k2 %+.3f %% (sigma %.3f %%), beam %+.4f deg (sigma %.4f), falloff chi2 %.1f / %d\n",
        lamp.id.c_str(), l.triangulation.rays.size(), dp.norm() * 1e3,
        std::sqrt(l.triangulation.covariance.trace()) * 1e3, std::sqrt(m2), dir_err * kRadToDeg,
        l.falloff.direction_sigma_rad * kRadToDeg, 100 * k2_err / lamp.k2, 100 * k2_sigma / lamp.k2,
        beam_err * kRadToDeg, beam_sigma * kRadToDeg, l.falloff.chi2, l.falloff.dof);
    EXPECT_LT(m2, 16.0) << lamp.id << ": position error beyond 4 sigma";
    EXPECT_LT(dir_err, 4 * l.falloff.direction_sigma_rad) << lamp.id;
    EXPECT_LT(std::abs(k2_err), 4 * k2_sigma) << lamp.id;
    EXPECT_LT(std::abs(beam_err), 4 * beam_sigma) << lamp.id;
    EXPECT_LT(dp.norm(), 0.01) << lamp.id;
    EXPECT_LT(dir_err * kRadToDeg, 0.5) << lamp.id;
    EXPECT_LT(std::abs(beam_err) * kRadToDeg, 0.5) << lamp.id;
    EXPECT_LT(std::abs(k2_err / lamp.k2), 0.02) << lamp.id;
    out.chi2_position += m2;
    ++out.lamps;
  }
  return out;
}

TEST(LightsAccuracy, DefaultStudioTruePoses) {
  const testing::LightsSession& s = DefaultSession();
  const LightEstimates e = EstimateLights(s.probe_camera, s.truth_views, s.blobs, s.studio.radiometric_alpha, {});
  const Errors err = ExpectAccurate(s.truth, e);
  // χ²(3·lamps) of the position errors within its central 99.9 % band (Wilson–Hilferty, z = 3.29).
  const double dof = 3.0 * err.lamps;
  EXPECT_LT(err.chi2_position, Chi2Upper(dof, 3.29));
  EXPECT_GT(err.chi2_position, Chi2Upper(dof, -3.29));
}

// The poses of lightcap register (true witnesses and T_rig_cam, so the poses carry the registration's own error,
// 0.3 px markers, and its covariance): the estimator's covariance takes the pose σ in, the bounds are the same.
TEST(LightsAccuracy, DefaultStudioRegisteredPoses) {
  const testing::LightsSession& s = DefaultSession();
  int failed = 0;
  const ProbeViewList views = testing::RegisteredViews(s, &failed);
  ASSERT_EQ(failed, 0);
  ASSERT_EQ(views.views.size(), s.truth.probes.size());
  const LightEstimates e = EstimateLights(s.probe_camera, views.views, s.blobs, s.studio.radiometric_alpha, {});
  ExpectAccurate(s.truth, e);
}

}  // namespace
}  // namespace lightcap::lights
