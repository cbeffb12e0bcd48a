// Tests of KannalaBrandt: cv::fisheye agreement, round trips past 90°, the fold and the domain reports.
#include "common/camera/kannala_brandt.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <random>
#include <string>
#include <vector>

#include "tests/common/camera/camera_test_params.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using testing::kProbeParams;
using testing::kRosFisheyeParams;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;
// As for the pinhole: ~1e3 times the rounding of a 6000-px projection, far below any formula difference.
constexpr double kPixelTol = 1e-9;

struct Lens {
  const char* name;
  const double* params;
  int width, height;
};
const Lens kLenses[] = {{"probe", kProbeParams.data(), testing::kProbeWidth, testing::kProbeHeight},
                        {"ros", kRosFisheyeParams.data(), testing::kRosFisheyeWidth, testing::kRosFisheyeHeight}};

Eigen::Vector2d ProjectOrDie(const double* params, const Eigen::Vector3d& p) {
  Eigen::Vector2d uv(std::nan(""), std::nan(""));
  EXPECT_TRUE(KannalaBrandt::Project(params, p.data(), uv.data())) << "p = " << p.transpose();
  return uv;
}

// A point at field angle θ (radians from the optical axis), azimuth φ and distance d.
Eigen::Vector3d PointAt(double theta, double phi, double d) {
  return d * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(KannalaBrandtTest, ProjectMatchesOpenCVFisheyeProjectPoints) {
  std::mt19937_64 rng = testing::TestRng();
  // OpenCV's fisheye model divides by z (θ = atan(r)), so it is defined for z > 0 only: compare there.
  std::uniform_real_distribution<double> theta_of(0, 89.5 * kDeg), phi_of(-kPi, kPi), d_of(0.2, 20);
  for (const Lens& lens : kLenses) {
    SCOPED_TRACE(lens.name);
    std::vector<Eigen::Vector3d> points = {Eigen::Vector3d(0, 0, 1)};
    while (points.size() < 5000) points.push_back(PointAt(theta_of(rng), phi_of(rng), d_of(rng)));
    std::vector<cv::Point3d> cv_points;
    for (const auto& p : points) cv_points.emplace_back(p.x(), p.y(), p.z());
    const double* k = lens.params;
    const cv::Matx33d K(k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1);
    const cv::Vec4d D(k[4], k[5], k[6], k[7]);
    std::vector<cv::Point2d> cv_uv;
    cv::fisheye::projectPoints(cv_points, cv_uv, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, 0.0);
    ASSERT_EQ(cv_uv.size(), points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d uv = ProjectOrDie(k, points[i]);
      ASSERT_LE((uv - Eigen::Vector2d(cv_uv[i].x, cv_uv[i].y)).norm(), kPixelTol) << "p = " << points[i].transpose();
    }
  }
}

TEST(KannalaBrandtTest, MaxValidThetaIsTheFoldOrPi) {
  // Probe: the slope 1 + 3k1θ² + … + 9k4θ⁸ crosses zero near 151°: a root, with the slope positive before it.
  const double* probe = kProbeParams.data();
  const double theta_max = KannalaBrandt::MaxValidTheta(probe);
  EXPECT_GT(theta_max, 140 * kDeg);
  EXPECT_LT(theta_max, 160 * kDeg);
  EXPECT_LE(std::abs(KannalaBrandt::ThetaDSlope(probe, theta_max * theta_max)), 1e-13);
  for (double t = 0; t < theta_max; t += 1e-3) ASSERT_GT(KannalaBrandt::ThetaDSlope(probe, t * t), 0) << t;
  EXPECT_LT(KannalaBrandt::ThetaDSlope(probe, (theta_max + 1e-9) * (theta_max + 1e-9)), 0);
  // The ROS lens and the ideal equidistant lens increase all the way round: π.
  EXPECT_EQ(KannalaBrandt::MaxValidTheta(kRosFisheyeParams.data()), kPi);
  const double equidistant[8] = {1000, 1000, 500, 500, 0, 0, 0, 0};
  EXPECT_EQ(KannalaBrandt::MaxValidTheta(equidistant), kPi);
  ::testing::Test::RecordProperty("probe_max_theta_deg", std::to_string(theta_max / kDeg));
}

// Every pixel of a grid over the whole image, borders and corners included: unproject, project back.
// The probe's corners are ~119° off-axis (black in a real image, but inside the model's domain).
TEST(KannalaBrandtTest, UnprojectRoundTripsOverTheWholeImage) {
  for (const Lens& lens : kLenses) {
    SCOPED_TRACE(lens.name);
    const int step = lens.width > 1000 ? 8 : 1;
    std::vector<double> us, vs;
    for (int u = 0; u < lens.width; u += step) us.push_back(u);
    for (int v = 0; v < lens.height; v += step) vs.push_back(v);
    us.push_back(lens.width - 1);
    vs.push_back(lens.height - 1);
    double max_theta = 0, max_residual = 0;
    int max_iterations = 0;
    for (const double u : us) {
      for (const double v : vs) {
        const double uv[2] = {u, v};
        Eigen::Vector3d bearing;
        const UnprojectStatus status = KannalaBrandt::Unproject(lens.params, uv, bearing.data());
        ASSERT_TRUE(status.ok()) << "(" << u << ", " << v << "): " << status.ToString();
        ASSERT_NEAR(bearing.norm(), 1.0, 4 * kEps);
        const double residual = (ProjectOrDie(lens.params, bearing) - Eigen::Vector2d(u, v)).norm();
        ASSERT_LE(residual, kPixelTol) << "(" << u << ", " << v << ")";
        max_theta = std::max(max_theta, std::acos(std::clamp(bearing.z(), -1.0, 1.0)));
        max_residual = std::max(max_residual, residual);
        max_iterations = std::max(max_iterations, status.iterations);
      }
    }
    std::cout << lens.name << ": " << us.size() * vs.size() << " pixels, max theta " << max_theta / kDeg
              << " deg, max residual " << max_residual << " px, max iterations " << max_iterations << "\n";
    ::testing::Test::RecordProperty(std::string(lens.name) + "_max_theta_deg", std::to_string(max_theta / kDeg));
    if (lens.params == kProbeParams.data()) {
      EXPECT_GT(max_theta, 110 * kDeg);
    }
  }
}

// Bearing → pixel → bearing for θ up to 110° (past 90°: z < 0). The angular error is the pixel tolerance
// (1e-10 px) over f·dθd/dθ (≥ 290 px·0.7 for these lenses up to 110°): < 1e-12 rad.
TEST(KannalaBrandtTest, BearingsRoundTripPast90Degrees) {
  std::mt19937_64 rng = testing::TestRng();
  std::uniform_real_distribution<double> theta_of(0, 110 * kDeg), phi_of(-kPi, kPi), d_of(0.2, 20);
  for (const Lens& lens : kLenses) {
    SCOPED_TRACE(lens.name);
    double max_theta = 0, max_error = 0;
    for (int i = 0; i < 20000; ++i) {
      const double theta = i == 0 ? 110 * kDeg : theta_of(rng);
      const Eigen::Vector3d p = PointAt(theta, phi_of(rng), d_of(rng));
      const Eigen::Vector2d uv = ProjectOrDie(lens.params, p);
      Eigen::Vector3d bearing;
      const UnprojectStatus status = KannalaBrandt::Unproject(lens.params, uv.data(), bearing.data());
      ASSERT_TRUE(status.ok()) << status.ToString();
      const double error = AngleBetween(bearing, p);
      ASSERT_LE(error, 1e-12) << "theta = " << theta / kDeg << " deg";
      max_theta = std::max(max_theta, theta);
      max_error = std::max(max_error, error);
    }
    std::cout << lens.name << ": bearings to " << max_theta / kDeg << " deg, max error " << max_error << " rad\n";
  }
}

TEST(KannalaBrandtTest, OpticalAxisIsExactAndTheTaylorBranchIsSeamless) {
  const double* k = kProbeParams.data();
  EXPECT_EQ(ProjectOrDie(k, Eigen::Vector3d(0, 0, 2.5)), Eigen::Vector2d(k[2], k[3]));
  const double principal[2] = {k[2], k[3]};
  Eigen::Vector3d bearing;
  ASSERT_TRUE(KannalaBrandt::Unproject(k, principal, bearing.data()).ok());
  EXPECT_EQ(bearing, Eigen::Vector3d(0, 0, 1));
  // Around the switch at (ρ/z)² = 1e-8 both branches give θd/ρ to ~ε: the pixel offsets are continuous.
  // (Principal point at 0 here, so that the offsets are not rounded to ε·cx.)
  std::array<double, 8> centred = kProbeParams;
  centred[2] = centred[3] = 0;
  for (const double q : {0.5e-4, 0.999999e-4, 1.000001e-4, 2e-4, 1e-12, 1e-200}) {
    const Eigen::Vector3d p(q * 0.6, q * 0.8, 1.0);
    const Eigen::Vector2d uv = ProjectOrDie(centred.data(), p);
    const double theta = std::atan2(q, 1.0);
    const double scale = KannalaBrandt::ThetaD(centred.data(), theta) / q;  // θd/ρ by the exact formula
    EXPECT_NEAR(uv.x(), centred[0] * scale * p.x(), 4 * kEps * std::abs(uv.x())) << "q = " << q;
    EXPECT_NEAR(uv.y(), centred[1] * scale * p.y(), 4 * kEps * std::abs(uv.y())) << "q = " << q;
  }
}

TEST(KannalaBrandtTest, ProjectRefusesRaysOutsideTheDomain) {
  const double* k = kProbeParams.data();
  const double theta_max = KannalaBrandt::MaxValidTheta(k);
  double uv[2] = {-7, -7};
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(1e-6, 0, -1),
                                   PointAt(theta_max + 1e-9, 0.3, 2.0), PointAt(170 * kDeg, -1.0, 2.0)}) {
    EXPECT_FALSE(KannalaBrandt::Project(k, p.data(), uv)) << "p = " << p.transpose();
    EXPECT_EQ(uv[0], -7);  // untouched
  }
  const Eigen::Vector3d just_inside = PointAt(theta_max - 1e-9, 0.3, 2.0);
  EXPECT_TRUE(KannalaBrandt::Project(k, just_inside.data(), uv));
  // Behind the camera is fine for a fisheye: 100° off-axis.
  const Eigen::Vector3d behind = PointAt(100 * kDeg, 2.0, 1.0);
  ASSERT_LT(behind.z(), 0);
  EXPECT_TRUE(KannalaBrandt::Project(k, behind.data(), uv));
}

TEST(KannalaBrandtTest, UnprojectReportsPixelsBeyondTheFold) {
  const double* k = kProbeParams.data();
  const double thetad_max = KannalaBrandt::ThetaD(k, KannalaBrandt::MaxValidTheta(k));
  const double beyond[2] = {k[2] + k[0] * thetad_max * 1.001, k[3]};
  Eigen::Vector3d bearing;
  const UnprojectStatus status = KannalaBrandt::Unproject(k, beyond, bearing.data());
  EXPECT_EQ(status.code, UnprojectCode::kOutsideDomain) << status.ToString();
  EXPECT_TRUE(std::isnan(bearing.x()));
  // Just inside the fold it still converges (the slope is small there, so allow more iterations).
  const double inside[2] = {k[2] + k[0] * thetad_max * 0.9999, k[3]};
  const UnprojectStatus ok = KannalaBrandt::Unproject(k, inside, bearing.data());
  EXPECT_TRUE(ok.ok()) << ok.ToString();
  // Too few iterations is reported as such, with the best bearing so far.
  UnprojectOptions one;
  one.max_iterations = 1;
  const double far[2] = {k[2] + 2500, k[3] + 1500};
  const UnprojectStatus cut = KannalaBrandt::Unproject(k, far, bearing.data(), one);
  EXPECT_EQ(cut.code, UnprojectCode::kNotConverged) << cut.ToString();
  EXPECT_GT(cut.residual_px, one.tolerance_px);
  EXPECT_NEAR(bearing.norm(), 1.0, 4 * kEps);
}

}  // namespace
}  // namespace lightcap
