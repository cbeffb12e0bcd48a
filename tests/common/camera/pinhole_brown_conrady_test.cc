// Tests of PinholeBrownConrady: OpenCV agreement, dense round trips over the image, domain and failure reports.
#include "common/camera/pinhole_brown_conrady.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "tests/common/camera/camera_test_params.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using testing::kWitnessHeight;
using testing::kWitnessParams;
using testing::kWitnessWidth;

constexpr double kEps = std::numeric_limits<double>::epsilon();

// The agreement and round-trip bound of the brief: 1e-9 px is ~1e4 times the rounding of a projection
// (ε·2000 px ≈ 4e-13 px), so it catches any difference of formula while leaving rounding far below it.
constexpr double kPixelTol = 1e-9;

Eigen::Vector2d ProjectOrDie(const double* params, const Eigen::Vector3d& p) {
  Eigen::Vector2d uv;
  EXPECT_TRUE(PinholeBrownConrady::Project(params, p.data(), uv.data())) << "p = " << p.transpose();
  return uv;
}

// Random points in the field of view: a random pixel of the image, its ray (Unproject), a random depth.
std::vector<Eigen::Vector3d> PointsInView(std::mt19937_64& rng, const double* params, int width, int height, int n) {
  std::uniform_real_distribution<double> u(0, width - 1), v(0, height - 1), depth(0.3, 30.0);
  std::vector<Eigen::Vector3d> points;
  while (static_cast<int>(points.size()) < n) {
    const double uv[2] = {u(rng), v(rng)};
    Eigen::Vector3d bearing;
    if (!PinholeBrownConrady::Unproject(params, uv, bearing.data()).ok()) continue;
    points.push_back(depth(rng) / bearing.z() * bearing);
  }
  return points;
}

TEST(PinholeBrownConradyTest, WithoutDistortionItIsThePinholeExactly) {
  const double params[9] = {1400, 1390, 960, 540, 0, 0, 0, 0, 0};
  const Eigen::Vector3d p(0.7, -0.3, 2.5);
  const Eigen::Vector2d uv = ProjectOrDie(params, p);
  EXPECT_NEAR(uv.x(), 1400 * 0.7 / 2.5 + 960, 4 * kEps * 1400);
  EXPECT_NEAR(uv.y(), 1390 * -0.3 / 2.5 + 540, 4 * kEps * 1400);
  EXPECT_EQ(PinholeBrownConrady::MaxValidRadius(params), std::numeric_limits<double>::infinity());
  // The optical axis lands on the principal point, exactly.
  EXPECT_EQ(ProjectOrDie(kWitnessParams.data(), Eigen::Vector3d(0, 0, 3)), Eigen::Vector2d(962.3, 538.7));
}

TEST(PinholeBrownConradyTest, ProjectMatchesOpenCVProjectPoints) {
  std::mt19937_64 rng = testing::TestRng();
  const double* params = kWitnessParams.data();
  std::vector<Eigen::Vector3d> points = PointsInView(rng, params, kWitnessWidth, kWitnessHeight, 5000);
  std::vector<cv::Point3d> cv_points;
  for (const auto& p : points) cv_points.emplace_back(p.x(), p.y(), p.z());
  const cv::Matx33d K(params[0], 0, params[2], 0, params[1], params[3], 0, 0, 1);
  const std::vector<double> dist(params + 4, params + 9);  // OpenCV's (k1, k2, p1, p2, k3): our order
  std::vector<cv::Point2d> cv_uv;
  cv::projectPoints(cv_points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, cv_uv);
  ASSERT_EQ(cv_uv.size(), points.size());
  double max_diff = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d uv = ProjectOrDie(params, points[i]);
    const double diff = (uv - Eigen::Vector2d(cv_uv[i].x, cv_uv[i].y)).norm();
    max_diff = std::max(max_diff, diff);
    ASSERT_LE(diff, kPixelTol) << "p = " << points[i].transpose();
  }
  ::testing::Test::RecordProperty("max_diff_px", std::to_string(max_diff));
}

// Every pixel of a 2-px grid over the whole image, borders and corners included: unproject, project back.
TEST(PinholeBrownConradyTest, UnprojectRoundTripsOverTheWholeImage) {
  const double* params = kWitnessParams.data();
  double max_residual = 0, max_radius = 0;
  int max_iterations = 0, count = 0;
  std::vector<double> us, vs;
  for (int u = 0; u < kWitnessWidth; u += 2) us.push_back(u);
  for (int v = 0; v < kWitnessHeight; v += 2) vs.push_back(v);
  us.push_back(kWitnessWidth - 1);
  vs.push_back(kWitnessHeight - 1);
  for (const double u : us) {
    for (const double v : vs) {
      const double uv[2] = {u, v};
      Eigen::Vector3d bearing;
      const UnprojectStatus status = PinholeBrownConrady::Unproject(params, uv, bearing.data());
      ASSERT_TRUE(status.ok()) << "(" << u << ", " << v << "): " << status.ToString();
      ASSERT_NEAR(bearing.norm(), 1.0, 4 * kEps);
      const Eigen::Vector2d back = ProjectOrDie(params, bearing);
      const double residual = (back - Eigen::Vector2d(u, v)).norm();
      ASSERT_LE(residual, kPixelTol) << "(" << u << ", " << v << ")";
      max_residual = std::max(max_residual, residual);
      max_iterations = std::max(max_iterations, status.iterations);
      max_radius = std::max(max_radius, std::hypot(bearing.x(), bearing.y()) / bearing.z());
      ++count;
    }
  }
  // The corners stay inside the invertible region with margin.
  EXPECT_LT(max_radius, PinholeBrownConrady::MaxValidRadius(params));
  ::testing::Test::RecordProperty("pixels", count);
  ::testing::Test::RecordProperty("max_residual_px", std::to_string(max_residual));
  ::testing::Test::RecordProperty("max_iterations", max_iterations);
}

// Bearing → pixel → bearing. Unproject's residual ≤ 1e-10 px (its tolerance) maps to an angle ≤ 1e-10 /
// (f·min slope of the distortion ≈ 1400·0.5) ≈ 1.5e-13 rad; 1e-12 rad is the brief's bound.
TEST(PinholeBrownConradyTest, BearingsRoundTripToPicoradians) {
  std::mt19937_64 rng = testing::TestRng();
  const double* params = kWitnessParams.data();
  for (const Eigen::Vector3d& p : PointsInView(rng, params, kWitnessWidth, kWitnessHeight, 20000)) {
    const Eigen::Vector2d uv = ProjectOrDie(params, p);
    Eigen::Vector3d bearing;
    const UnprojectStatus status = PinholeBrownConrady::Unproject(params, uv.data(), bearing.data());
    ASSERT_TRUE(status.ok()) << status.ToString();
    const Eigen::Vector3d expected = p.normalized();
    ASSERT_LE(std::atan2(bearing.cross(expected).norm(), bearing.dot(expected)), 1e-12) << "p = " << p.transpose();
  }
}

// k1 = −0.6 alone folds at r² = 1/(3·0.6): r_max = 0.745, where the distorted radius peaks at
// r_d,max = r_max·(1 − 0.6·r_max²) = (2/3)·r_max = 0.497. A 1920×1080 image at f = 1400 reaches r_d = 0.79:
// its outer pixels are the image of no ray. Unproject must say so, and must still invert the inner pixels.
TEST(PinholeBrownConradyTest, UnprojectReportsPixelsOutsideTheInvertibleRegion) {
  const double params[9] = {1400, 1400, 960, 540, -0.6, 0, 0, 0, 0};
  const double r_max = std::sqrt(1 / (3 * 0.6));
  EXPECT_NEAR(PinholeBrownConrady::MaxValidRadius(params), r_max, 1e-14);
  const double rd_max = r_max * 2 / 3;
  int inside = 0, outside = 0;
  for (int u = 0; u < 1920; u += 8) {
    for (int v = 0; v < 1080; v += 8) {
      const double uv[2] = {static_cast<double>(u), static_cast<double>(v)};
      const double rd = std::hypot((u - 960) / 1400.0, (v - 540) / 1400.0);
      Eigen::Vector3d bearing;
      const UnprojectStatus status = PinholeBrownConrady::Unproject(params, uv, bearing.data());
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
}

TEST(PinholeBrownConradyTest, ProjectRefusesPointsOutsideTheDomain) {
  const double* params = kWitnessParams.data();
  const double r_max = PinholeBrownConrady::MaxValidRadius(params);
  ASSERT_TRUE(std::isfinite(r_max));
  double uv[2] = {-7, -7};
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0.2, -1), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 0, 1e-7),
        Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(r_max * (1 + 1e-9), 0, 1), Eigen::Vector3d(0, 2 * r_max, 1)}) {
    EXPECT_FALSE(PinholeBrownConrady::Project(params, p.data(), uv)) << "p = " << p.transpose();
    EXPECT_EQ(uv[0], -7);  // untouched
  }
  const Eigen::Vector3d just_inside(r_max * (1 - 1e-9), 0, 1);
  EXPECT_TRUE(PinholeBrownConrady::Project(params, just_inside.data(), uv));
}

TEST(PinholeBrownConradyTest, UnprojectRejectsInvalidOptions) {
  UnprojectOptions options;
  options.tolerance_px = 0;
  const double uv[2] = {100, 100};
  double bearing[3];
  const UnprojectStatus status = PinholeBrownConrady::Unproject(kWitnessParams.data(), uv, bearing, options);
  EXPECT_EQ(status.code, UnprojectCode::kInvalidArgument);
  EXPECT_TRUE(std::isnan(bearing[0]));
  std::string why;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_NE(why.find("tolerance_px"), std::string::npos);
}

}  // namespace
}  // namespace lightcap
