// Tests of PinholeRational: OpenCV agreement (CALIB_RATIONAL_MODEL), round trips over the image, the domain.
#include "common/camera/pinhole_rational.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "common/camera/pinhole_brown_conrady.h"
#include "tests/common/camera/camera_test_params.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using testing::kRationalParams;
using testing::kWitnessHeight;
using testing::kWitnessWidth;

constexpr double kEps = std::numeric_limits<double>::epsilon();
// As PinholeBrownConrady's tests: ~1e4 times the rounding of a projection at 2000 px, far below any formula error.
constexpr double kPixelTol = 1e-9;

Eigen::Vector2d ProjectOrDie(const double* params, const Eigen::Vector3d& p) {
  Eigen::Vector2d uv;
  EXPECT_TRUE(PinholeRational::Project(params, p.data(), uv.data())) << "p = " << p.transpose();
  return uv;
}

// Random points in the field of view: a random pixel, its ray (Unproject), a random depth.
std::vector<Eigen::Vector3d> PointsInView(std::mt19937_64& rng, const double* params, int n) {
  std::uniform_real_distribution<double> u(0, kWitnessWidth - 1), v(0, kWitnessHeight - 1), depth(0.3, 30.0);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < n) {
    const double uv[2] = {u(rng), v(rng)};
    Eigen::Vector3d bearing;
    if (!PinholeRational::Unproject(params, uv, bearing.data()).ok()) continue;
    points.push_back(depth(rng) / bearing.z() * bearing);
  }
  return points;
}

TEST(PinholeRationalTest, WithoutDenominatorItIsBrownConrady) {
  const double bc[9] = {1400, 1398.5, 962.3, 538.7, -0.28, 0.1, 1e-4, -1.2e-4, -0.02};
  const double rational[12] = {1400, 1398.5, 962.3, 538.7, -0.28, 0.1, 1e-4, -1.2e-4, -0.02, 0, 0, 0};
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.7, -0.3, 2.5), Eigen::Vector3d(0, 0, 1),
                                   Eigen::Vector3d(-1.1, 0.6, 2.0)}) {
    Eigen::Vector2d a;
    ASSERT_TRUE(PinholeBrownConrady::Project(bc, p.data(), a.data()));
    EXPECT_LE((ProjectOrDie(rational, p) - a).norm(), 4 * kEps * 2000) << p.transpose();
  }
  EXPECT_EQ(PinholeRational::MaxValidRadius(rational), PinholeBrownConrady::MaxValidRadius(bc));
}

TEST(PinholeRationalTest, ProjectMatchesOpenCVProjectPointsWithTheRationalModel) {
  std::mt19937_64 rng = testing::TestRng();
  const double* params = kRationalParams.data();
  const std::vector<Eigen::Vector3d> points = PointsInView(rng, params, 5000);
  std::vector<cv::Point3d> cv_points;
  for (const auto& p : points) cv_points.emplace_back(p.x(), p.y(), p.z());
  const cv::Matx33d K(params[0], 0, params[2], 0, params[1], params[3], 0, 0, 1);
  // OpenCV's 8-element distCoeffs (k1, k2, p1, p2, k3, k4, k5, k6) = CALIB_RATIONAL_MODEL: our order.
  const std::vector<double> dist(params + 4, params + 12);
  std::vector<cv::Point2d> cv_uv;
  cv::projectPoints(cv_points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, cv_uv);
  ASSERT_EQ(cv_uv.size(), points.size());
  double max_diff = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double diff = (ProjectOrDie(params, points[i]) - Eigen::Vector2d(cv_uv[i].x, cv_uv[i].y)).norm();
    max_diff = std::max(max_diff, diff);
    ASSERT_LE(diff, kPixelTol) << "p = " << points[i].transpose();
  }
  ::testing::Test::RecordProperty("max_diff_px", std::to_string(max_diff));
}

// Every pixel of a 2-px grid over the whole 1920×1080 image, borders and corners included.
TEST(PinholeRationalTest, UnprojectRoundTripsOverTheWholeImage) {
  const double* params = kRationalParams.data();
  std::vector<double> us, vs;
  for (int u = 0; u < kWitnessWidth; u += 2) us.push_back(u);
  for (int v = 0; v < kWitnessHeight; v += 2) vs.push_back(v);
  us.push_back(kWitnessWidth - 1);
  vs.push_back(kWitnessHeight - 1);
  double max_residual = 0;
  int max_iterations = 0;
  for (const double u : us) {
    for (const double v : vs) {
      const double uv[2] = {u, v};
      Eigen::Vector3d bearing;
      const UnprojectStatus status = PinholeRational::Unproject(params, uv, bearing.data());
      ASSERT_TRUE(status.ok()) << "(" << u << ", " << v << "): " << status.ToString();
      ASSERT_NEAR(bearing.norm(), 1.0, 4 * kEps);
      const double residual = (ProjectOrDie(params, bearing) - Eigen::Vector2d(u, v)).norm();
      ASSERT_LE(residual, kPixelTol) << "(" << u << ", " << v << ")";
      max_residual = std::max(max_residual, residual);
      max_iterations = std::max(max_iterations, status.iterations);
    }
  }
  ::testing::Test::RecordProperty("max_residual_px", std::to_string(max_residual));
  ::testing::Test::RecordProperty("max_iterations", max_iterations);
}

// Bearing → pixel → bearing: a residual ≤ 1e-10 px (Unproject's tolerance) is ≤ 1e-10 / (f·min slope ≈ 1130·0.5)
// ≈ 2e-13 rad; 1e-12 rad as for PinholeBrownConrady.
TEST(PinholeRationalTest, BearingsRoundTripToPicoradians) {
  std::mt19937_64 rng = testing::TestRng();
  const double* params = kRationalParams.data();
  for (const Eigen::Vector3d& p : PointsInView(rng, params, 20000)) {
    const Eigen::Vector2d uv = ProjectOrDie(params, p);
    Eigen::Vector3d bearing;
    const UnprojectStatus status = PinholeRational::Unproject(params, uv.data(), bearing.data());
    ASSERT_TRUE(status.ok()) << status.ToString();
    const Eigen::Vector3d expected = p.normalized();
    ASSERT_LE(std::atan2(bearing.cross(expected).norm(), bearing.dot(expected)), 1e-12) << "p = " << p.transpose();
  }
}

// A denominator alone, k4 = 0.6: r ↦ r/(1 + 0.6r²) peaks where RadialSlope = 1 − 0.6r² = 0, r_max = 1/√0.6 = 1.291,
// at r_d,max = r_max/2 = 0.645. The 1920×1080 image at f = 1400 reaches r_d = 0.79: its outer pixels are the image
// of no ray and Unproject must say so (kNotConverged above tolerance, or kOutsideDomain with a NaN bearing), while
// the inner ones invert; Project refuses the points past the fold.
TEST(PinholeRationalTest, TheFoldOfTheDenominatorIsRefused) {
  const double params[12] = {1400, 1400, 960, 540, 0, 0, 0, 0, 0, 0.6, 0, 0};
  const double r_max = 1 / std::sqrt(0.6);
  EXPECT_NEAR(PinholeRational::MaxValidRadius(params), r_max, 1e-14);
  const double rd_max = r_max / 2;
  int inside = 0, outside = 0;
  for (int u = 0; u < 1920; u += 8) {
    for (int v = 0; v < 1080; v += 8) {
      const double uv[2] = {static_cast<double>(u), static_cast<double>(v)};
      const double rd = std::hypot((u - 960) / 1400.0, (v - 540) / 1400.0);
      Eigen::Vector3d bearing;
      const UnprojectStatus status = PinholeRational::Unproject(params, uv, bearing.data());
      if (rd > rd_max * (1 + 1e-6)) {
        ++outside;
        ASSERT_FALSE(status.ok()) << "(" << u << ", " << v << ") r_d = " << rd << ": " << status.ToString();
        if (status.code == UnprojectCode::kNotConverged) {
          ASSERT_GT(status.residual_px, UnprojectOptions().tolerance_px);
        } else {
          ASSERT_EQ(status.code, UnprojectCode::kOutsideDomain);
          ASSERT_TRUE(std::isnan(bearing.x()));
        }
      } else if (rd < rd_max * (1 - 1e-3)) {
        ++inside;
        ASSERT_TRUE(status.ok()) << "(" << u << ", " << v << ") r_d = " << rd << ": " << status.ToString();
        ASSERT_LE((ProjectOrDie(params, bearing) - Eigen::Vector2d(u, v)).norm(), kPixelTol);
      }
    }
  }
  EXPECT_GT(inside, 1000);
  EXPECT_GT(outside, 1000);
  double uv[2] = {-7, -7};
  const Eigen::Vector3d past(r_max * (1 + 1e-9), 0, 1), before(r_max * (1 - 1e-9), 0, 1);
  EXPECT_FALSE(PinholeRational::Project(params, past.data(), uv));
  EXPECT_EQ(uv[0], -7);  // untouched
  EXPECT_TRUE(PinholeRational::Project(params, before.data(), uv));
}

// k4 = −1: D = 1 − r² has a pole at r = 1 while RadialSlope = 1 + r² stays positive: the domain ends at the pole.
TEST(PinholeRationalTest, ThePoleOfTheDenominatorIsRefused) {
  const double params[12] = {1000, 1000, 500, 500, 0, 0, 0, 0, 0, -1, 0, 0};
  EXPECT_NEAR(PinholeRational::MaxValidRadius(params), 1.0, 1e-14);
  double uv[2] = {-7, -7};
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(1 + 1e-9, 0, 1), Eigen::Vector3d(0, 3, 1),
                                   Eigen::Vector3d(0.1, 0.2, -1), Eigen::Vector3d(1, 0, 1e-7)}) {
    EXPECT_FALSE(PinholeRational::Project(params, p.data(), uv)) << "p = " << p.transpose();
    EXPECT_EQ(uv[0], -7);
  }
  EXPECT_TRUE(PinholeRational::Project(params, Eigen::Vector3d(1 - 1e-9, 0, 1).data(), uv));
}

TEST(PinholeRationalTest, TheRealLensHasNoFoldAndRefusesWhatIsBehind) {
  const double* params = kRationalParams.data();
  // Its radial map r·N/D tends to r·k3/k6 and never turns over: the domain is the half-space in front.
  EXPECT_EQ(PinholeRational::MaxValidRadius(params), std::numeric_limits<double>::infinity());
  double uv[2];
  EXPECT_FALSE(PinholeRational::Project(params, Eigen::Vector3d(0, 0, -1).data(), uv));
  EXPECT_FALSE(PinholeRational::Project(params, Eigen::Vector3d(1, 0, 0).data(), uv));
  UnprojectOptions options;
  options.max_iterations = 0;
  Eigen::Vector3d bearing;
  const UnprojectStatus status = PinholeRational::Unproject(params, Eigen::Vector2d(5, 5).data(), bearing.data(),
                                                            options);
  EXPECT_EQ(status.code, UnprojectCode::kInvalidArgument);
}

}  // namespace
}  // namespace lightcap
