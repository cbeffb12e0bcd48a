// Tests of rotation.h: identities at machine precision, near 0 and π, and averaging under injected noise.
#include "common/geometry/rotation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kPi = std::numbers::pi;

Eigen::Vector3d RandomAxis(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  } while (v.norm() < 1e-3);
  return v.normalized();
}

// Angle-axis with a random axis and θ uniform in [0, θ_max).
Eigen::Vector3d RandomAngleAxis(std::mt19937_64& rng, double theta_max = kPi) {
  return std::uniform_real_distribution<double>(0.0, theta_max)(rng) * RandomAxis(rng);
}

Eigen::Vector3d NoiseVector(std::mt19937_64& rng, double sigma) {
  std::normal_distribution<double> normal(0.0, sigma);
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
}

Eigen::Matrix3d EigenRotation(const Eigen::Vector3d& aa) {
  const double theta = aa.norm();
  if (theta == 0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(theta, aa / theta).toRotationMatrix();
}

// Entries of a rotation matrix are sums of three products of O(1) factors that Eigen and Rodrigues' formula
// round differently; with sin/cos themselves correct to 1 ulp the two agree to a few ε. 8ε leaves a factor ~2.
constexpr double kMatrixTol = 8 * kEps;

TEST(RotationTest, ZeroAngleAxisIsExactlyIdentity) {
  const double aa[3] = {0, 0, 0};
  EXPECT_EQ(AngleAxisToRotationMatrix(aa), Eigen::Matrix3d::Identity());
  const double p[3] = {1.5, -2, 3};
  double out[3];
  AngleAxisRotatePoint(aa, p, out);
  EXPECT_EQ(out[0], p[0]);
  EXPECT_EQ(out[1], p[1]);
  EXPECT_EQ(out[2], p[2]);
  EXPECT_EQ(AngleAxisToQuaternion(Eigen::Vector3d::Zero()).coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_EQ(QuaternionToAngleAxis(Eigen::Quaterniond::Identity()), Eigen::Vector3d::Zero());
  EXPECT_EQ(RotationAngle(Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity()), 0.0);
}

TEST(RotationTest, AngleAxisToRotationMatrixMatchesEigen) {
  std::mt19937_64 rng = testing::TestRng();
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d aa = RandomAngleAxis(rng);
    const Eigen::Matrix3d R = AngleAxisToRotationMatrix(aa.data());
    ASSERT_LE((R - EigenRotation(aa)).cwiseAbs().maxCoeff(), kMatrixTol) << "aa = " << aa.transpose();
    // Orthonormal with det +1: each entry of RᵀR (or term of det R) sums three products of entries that
    // carry the error above, so twice the tolerance.
    ASSERT_LE((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 2 * kMatrixTol);
    ASSERT_NEAR(R.determinant(), 1.0, 2 * kMatrixTol);
  }
}

TEST(RotationTest, AngleAxisRotatePointMatchesMatrixAndMayAlias) {
  std::mt19937_64 rng = testing::TestRng();
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d aa = RandomAngleAxis(rng);
    const Eigen::Vector3d p = NoiseVector(rng, 10.0);
    Eigen::Vector3d out;
    AngleAxisRotatePoint(aa.data(), p.data(), out.data());
    // |p| scales every term; the matrix path has one more rounding per entry.
    ASSERT_LE((out - EigenRotation(aa) * p).norm(), 2 * kMatrixTol * p.norm()) << "aa = " << aa.transpose();
    Eigen::Vector3d in_place = p;
    AngleAxisRotatePoint(aa.data(), in_place.data(), in_place.data());
    ASSERT_EQ(in_place, out);
  }
  const double quarter_turn_z[3] = {0, 0, kPi / 2}, x_axis[3] = {1, 0, 0};
  double y_axis[3];
  AngleAxisRotatePoint(quarter_turn_z, x_axis, y_axis);
  EXPECT_NEAR(y_axis[0], 0, kEps);
  EXPECT_NEAR(y_axis[1], 1, kEps);
  EXPECT_NEAR(y_axis[2], 0, kEps);
}

TEST(RotationTest, QuaternionRotatePointIsWxyzOrderAndNormalises) {
  std::mt19937_64 rng = testing::TestRng();
  std::uniform_real_distribution<double> scale_of(0.1, 10.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Quaterniond q = AngleAxisToQuaternion(RandomAngleAxis(rng));
    const double s = scale_of(rng);
    const double q_wxyz[4] = {s * q.w(), s * q.x(), s * q.y(), s * q.z()};  // not unit on purpose
    const Eigen::Vector3d p = NoiseVector(rng, 10.0);
    Eigen::Vector3d out;
    QuaternionRotatePoint(q_wxyz, p.data(), out.data());
    ASSERT_LE((out - q * p).norm(), 2 * kMatrixTol * p.norm()) << "q = " << q.coeffs().transpose();
  }
}

TEST(RotationTest, QuaternionAngleAxisRoundTrips) {
  std::mt19937_64 rng = testing::TestRng();
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d aa = RandomAngleAxis(rng, kPi - 1e-6);
    const Eigen::Quaterniond q = AngleAxisToQuaternion(aa);
    ASSERT_NEAR(q.norm(), 1.0, 2 * kEps);
    // Same rotation as Eigen's AngleAxis → quaternion, up to sign.
    const Eigen::Quaterniond q_eigen(EigenRotation(aa));
    ASSERT_LE(std::min((q.coeffs() - q_eigen.coeffs()).norm(), (q.coeffs() + q_eigen.coeffs()).norm()), kMatrixTol);
    // aa → q → aa: atan2 of (sin, cos) of θ/2 returns θ to a few ulp; away from π the axis too.
    ASSERT_LE((QuaternionToAngleAxis(q) - aa).norm(), 8 * kEps * (1 + aa.norm())) << "aa = " << aa.transpose();
    // −q is the same rotation and gives the same angle-axis.
    ASSERT_LE((QuaternionToAngleAxis(Eigen::Quaterniond(-q.coeffs())) - aa).norm(), 8 * kEps * (1 + aa.norm()));
    ASSERT_LE((RotationMatrixToAngleAxis(EigenRotation(aa)) - aa).norm(), 16 * kEps * (1 + aa.norm()));
  }
}

TEST(RotationTest, TinyAnglesKeepFullRelativePrecision) {
  std::mt19937_64 rng = testing::TestRng();
  for (const double theta : {1e-300, 1e-100, 1e-20, 1e-12, 1e-8, 1e-5, 9.9e-4, 1e-3, 1.01e-3, 1e-2}) {
    const Eigen::Vector3d aa = theta * RandomAxis(rng);
    // Rotation matrix and point rotation agree with Eigen (which takes sin and cos of θ directly).
    ASSERT_LE((AngleAxisToRotationMatrix(aa.data()) - EigenRotation(aa)).cwiseAbs().maxCoeff(), kMatrixTol)
        << "theta = " << theta;
    // The angle-axis vector survives the quaternion round trip with relative accuracy (not absolute ε).
    const Eigen::Vector3d back = QuaternionToAngleAxis(AngleAxisToQuaternion(aa));
    ASSERT_LE((back - aa).norm(), 4 * kEps * theta) << "theta = " << theta;
    // First order: R·p ≈ p + aa × p, the rest is O(θ²).
    const Eigen::Vector3d p(1, 2, 3);
    Eigen::Vector3d out;
    AngleAxisRotatePoint(aa.data(), p.data(), out.data());
    ASSERT_LE((out - (p + aa.cross(p))).norm(), theta * theta * p.norm() + 4 * kEps * p.norm());
  }
}

TEST(RotationTest, AnglesNearPiRoundTrip) {
  std::mt19937_64 rng = testing::TestRng();
  for (const double delta : {0.0, 1e-15, 1e-12, 1e-8, 1e-4, 1e-2}) {
    const Eigen::Vector3d axis = RandomAxis(rng);
    const Eigen::Vector3d aa = (kPi - delta) * axis;
    const Eigen::Matrix3d R = AngleAxisToRotationMatrix(aa.data());
    ASSERT_LE((R - EigenRotation(aa)).cwiseAbs().maxCoeff(), kMatrixTol) << "delta = " << delta;
    // The angle comes back to a few ε absolute (acos would lose √ε here); the rotation itself too.
    const Eigen::Vector3d from_matrix = RotationMatrixToAngleAxis(R);
    ASSERT_NEAR(from_matrix.norm(), kPi - delta, 16 * kEps) << "delta = " << delta;
    ASSERT_LE((AngleAxisToRotationMatrix(from_matrix.data()) - R).cwiseAbs().maxCoeff(), 4 * kMatrixTol);
    const Eigen::Vector3d from_quaternion = QuaternionToAngleAxis(AngleAxisToQuaternion(aa));
    ASSERT_NEAR(from_quaternion.norm(), kPi - delta, 8 * kEps) << "delta = " << delta;
  }
}

TEST(RotationTest, RotationAngleIsAccurateNearZeroAndPi) {
  std::mt19937_64 rng = testing::TestRng();
  for (const double theta :
       {0.0, 1e-14, 1e-10, 1e-6, 1e-3, 0.5, 1.0, 2.0, kPi - 1e-3, kPi - 1e-6, kPi - 1e-10, kPi - 1e-14, kPi}) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector3d base = RandomAngleAxis(rng);
      const Eigen::Matrix3d R_a = EigenRotation(base);
      const Eigen::Matrix3d R_b = R_a * EigenRotation(theta * RandomAxis(rng));
      // Entries of R_aᵀ·R_b carry a few ε of rounding; atan2 turns that into a few ε of angle anywhere.
      ASSERT_NEAR(RotationAngle(R_a, R_b), theta, 16 * kEps) << "theta = " << theta;
      const Eigen::Quaterniond q_a(R_a), q_b(R_b);
      ASSERT_NEAR(RotationAngle(q_a, q_b), theta, 16 * kEps) << "theta = " << theta;
      ASSERT_NEAR(RotationAngle(q_a, Eigen::Quaterniond(-q_b.coeffs())), theta, 16 * kEps);
    }
  }
}

// Rotations R_i = R_mean·exp([v_i]×) with v_i ~ N(0, σ²·I₃).
std::vector<Eigen::Quaterniond> NoisyRotations(std::mt19937_64& rng, const Eigen::Quaterniond& mean, int n,
                                               double sigma) {
  std::vector<Eigen::Quaterniond> out;
  for (int i = 0; i < n; ++i) out.push_back(mean * AngleAxisToQuaternion(NoiseVector(rng, sigma)));
  return out;
}

TEST(RotationAverageTest, IdentitiesOfTheChordalMean) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -1).normalized();
  const Eigen::Quaterniond a = AngleAxisToQuaternion(0.2 * axis), b = AngleAxisToQuaternion(1.0 * axis);
  // Two rotations about one axis: the mean is half-way; −b is the same rotation.
  for (const auto& pair : {std::vector{a, b}, std::vector{a, Eigen::Quaterniond(-b.coeffs())}}) {
    const auto mean = AverageRotations(pair);
    ASSERT_TRUE(mean.has_value());
    EXPECT_NEAR(RotationAngle(*mean, AngleAxisToQuaternion(0.6 * axis)), 0, 16 * kEps);
  }
  // A zero weight removes a rotation; one rotation is its own mean.
  const auto only_b = AverageRotations({a, b}, {0.0, 2.0});
  ASSERT_TRUE(only_b.has_value());
  EXPECT_NEAR(RotationAngle(*only_b, b), 0, 16 * kEps);
  const auto robust_b = RobustAverageRotations({b});
  ASSERT_TRUE(robust_b.has_value());
  EXPECT_NEAR(RotationAngle(robust_b->rotation, b), 0, 16 * kEps);
  EXPECT_TRUE(robust_b->converged);
}

TEST(RotationAverageTest, InvalidInputIsReportedNotAveraged) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  std::string why;
  EXPECT_FALSE(AverageRotations({}, {}, &why).has_value());
  EXPECT_EQ(why, "no rotations to average");
  EXPECT_FALSE(AverageRotations({q, q}, {1.0}, &why).has_value());
  EXPECT_NE(why.find("1 weights for 2 rotations"), std::string::npos) << why;
  EXPECT_FALSE(AverageRotations({q}, {-1.0}, &why).has_value());
  EXPECT_FALSE(AverageRotations({q}, {std::nan("")}, &why).has_value());
  EXPECT_FALSE(AverageRotations({q, q}, {0.0, 0.0}, &why).has_value());
  EXPECT_EQ(why, "all weights are 0");
  EXPECT_FALSE(AverageRotations({Eigen::Quaterniond(0, 0, 0, 0)}, {}, &why).has_value());
  RobustRotationAverageOptions bad;
  bad.max_iterations = 0;
  EXPECT_FALSE(RobustAverageRotations({q}, {}, bad, &why).has_value());
  EXPECT_NE(why.find("max_iterations"), std::string::npos) << why;
}

// Tangent-space noise v_i ~ N(0, σ²·I₃) around R_mean: to first order the chordal mean is R_mean·exp(v̄) with
// v̄ = Σ v_i / n ~ N(0, σ²/n·I₃) (the second-order terms are symmetric and cancel in the projection onto SO(3)),
// so |v̄|·√n/σ follows a χ distribution with 3 degrees of freedom: P(χ₃ > 5) ≈ 1.5e-5. Bound: 5·σ/√n.
TEST(RotationAverageTest, ChordalMeanRecoversTheMeanWithinNoiseBound) {
  std::mt19937_64 rng = testing::TestRng();
  const double sigma = 0.01;  // rad (0.57°), a witness camera's orientation noise
  const int n = 200;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Quaterniond truth = AngleAxisToQuaternion(RandomAngleAxis(rng));
    const auto mean = AverageRotations(NoisyRotations(rng, truth, n, sigma));
    ASSERT_TRUE(mean.has_value());
    ASSERT_LE(RotationAngle(*mean, truth), 5 * sigma / std::sqrt(n)) << "trial " << trial;
  }
}

// Robust mean with m outliers among n inliers v_i ~ N(0, σ²·I₃) (tangent space at the true mean). At the L1
// median x the unit pulls balance: Σ_in (x − v_i)/|x − v_i| + Σ_out (x − o_i)/|x − o_i| = 0. Linearised in x
// (|x| ≪ σ), the inlier sum is −Σ u_i + H·x with H ≈ n·(2/3)·E[1/|v|]·I = n·(2/3)·√(2/π)/σ·I, and the unit
// vectors u_i (inliers) and the outlier directions (isotropic, far away) each have covariance I/3. Hence
// x ≈ H⁻¹·(sum of n + m isotropic unit vectors), per-axis σ_x = √((n + m)/3)·(3/2)·√(π/2)·σ/n, and |x|/σ_x
// is χ₃ distributed: bound 5·σ_x (P ≈ 1.5e-5). Inliers lie within 5.5·σ of the truth (P(χ₃ > 5.5) ≈ 7e-7
// each); outliers are drawn at least 0.3 rad = 30σ away, so the residuals separate them.
TEST(RotationAverageTest, RobustMeanIgnoresTwentyPercentOutliers) {
  std::mt19937_64 rng = testing::TestRng();
  const double sigma = 0.01;
  const int n = 160, m = 40;  // 20 % outliers
  const double sigma_x = std::sqrt((n + m) / 3.0) * 1.5 * std::sqrt(kPi / 2) * sigma / n;
  std::uniform_real_distribution<double> outlier_angle(0.3, kPi);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Quaterniond truth = AngleAxisToQuaternion(RandomAngleAxis(rng));
    std::vector<Eigen::Quaterniond> rotations = NoisyRotations(rng, truth, n, sigma);
    for (int j = 0; j < m; ++j)
      rotations.push_back(truth * AngleAxisToQuaternion(outlier_angle(rng) * RandomAxis(rng)));
    std::shuffle(rotations.begin(), rotations.end(), rng);

    const auto robust = RobustAverageRotations(rotations);
    ASSERT_TRUE(robust.has_value());
    EXPECT_TRUE(robust->converged) << "after " << robust->iterations << " iterations";
    const double robust_error = RotationAngle(robust->rotation, truth);
    const double chordal_error = RotationAngle(*AverageRotations(rotations), truth);
    ASSERT_LE(robust_error, 5 * sigma_x) << "trial " << trial << ", chordal mean error " << chordal_error;

    ASSERT_EQ(robust->residuals_rad.size(), rotations.size());
    double cost = 0;
    for (size_t i = 0; i < rotations.size(); ++i) {
      const bool inlier = RotationAngle(rotations[i], truth) < 0.3;
      const double threshold = 5.5 * sigma + 5 * sigma_x;  // inlier bound plus the mean's own error
      if (inlier) {
        ASSERT_LT(robust->residuals_rad[i], threshold) << "inlier " << i;
      } else {
        ASSERT_GT(robust->residuals_rad[i], 0.3 - 5 * sigma_x) << "outlier " << i;
      }
      ASSERT_NEAR(robust->residuals_rad[i], RotationAngle(robust->rotation, rotations[i]), 16 * kEps);
      cost += robust->residuals_rad[i];
    }
    EXPECT_NEAR(robust->cost_rad, cost, 1e-12 * cost);
  }
}

TEST(RotationAverageTest, RobustMeanWithoutOutliersIsNearTheChordalMean) {
  std::mt19937_64 rng = testing::TestRng();
  const double sigma = 0.01;
  const int n = 100;
  const Eigen::Quaterniond truth = AngleAxisToQuaternion(RandomAngleAxis(rng));
  const auto rotations = NoisyRotations(rng, truth, n, sigma);
  const auto robust = RobustAverageRotations(rotations);
  ASSERT_TRUE(robust.has_value());
  EXPECT_TRUE(robust->converged);
  // Same derivation as above with m = 0.
  const double sigma_x = std::sqrt(n / 3.0) * 1.5 * std::sqrt(kPi / 2) * sigma / n;
  EXPECT_LE(RotationAngle(robust->rotation, truth), 5 * sigma_x);
}

}  // namespace
}  // namespace lightcap
