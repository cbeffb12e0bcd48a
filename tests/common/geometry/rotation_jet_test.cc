// Rotation templates with ceres::Jet: derivatives finite at θ = 0, equal to numeric ones and to Ceres' (long double).
#include <ceres/jet.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "common/geometry/rotation.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using Jet6 = ceres::Jet<double, 6>;  // d/d(aa, p)
using Jet7 = ceres::Jet<double, 7>;  // d/d(q, p)

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Central differences with h = ε^(1/3)·max(1, |x_j|): truncation O(h²·f''') and rounding O(ε·f/h), both
// ~1e-10 relative for these O(1)-curvature maps, so 1e-6 relative leaves four orders of margin.
template <int N, typename F>
Eigen::Matrix<double, 3, N> NumericJacobian(const F& f, const Eigen::Matrix<double, N, 1>& x) {
  Eigen::Matrix<double, 3, N> J;
  for (int j = 0; j < N; ++j) {
    const double h = std::cbrt(kEps) * std::max(1.0, std::abs(x(j)));
    Eigen::Matrix<double, N, 1> plus = x, minus = x;
    plus(j) += h;
    minus(j) -= h;
    J.col(j) = (f(plus) - f(minus)) / (plus(j) - minus(j));
  }
  return J;
}

Eigen::Vector3d RotateAa(const Eigen::Matrix<double, 6, 1>& x) {
  Eigen::Vector3d out;
  lightcap::AngleAxisRotatePoint(x.data(), x.data() + 3, out.data());
  return out;
}

Eigen::Matrix<double, 3, 6> JetJacobianAa(const Eigen::Matrix<double, 6, 1>& x, Eigen::Vector3d* value) {
  Jet6 in[6], out[3];
  for (int j = 0; j < 6; ++j) in[j] = Jet6(x(j), j);
  lightcap::AngleAxisRotatePoint(in, in + 3, out);
  Eigen::Matrix<double, 3, 6> J;
  for (int i = 0; i < 3; ++i) {
    J.row(i) = out[i].v.transpose();
    (*value)(i) = out[i].a;
  }
  return J;
}

void ExpectColumnsNear(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected, double rel_tol) {
  for (int j = 0; j < actual.cols(); ++j) {
    EXPECT_LE((actual.col(j) - expected.col(j)).norm(), rel_tol * std::max(expected.col(j).norm(), 1e-300))
        << "column " << j << ": " << actual.col(j).transpose() << " vs " << expected.col(j).transpose();
  }
}

TEST(RotationJetTest, AngleAxisDerivativeAtZeroIsMinusCrossOfPoint) {
  const Eigen::Vector3d p(0.5, -1.5, 2.0);
  Eigen::Matrix<double, 6, 1> x;
  x << 0, 0, 0, p;
  Eigen::Vector3d value;
  const Eigen::Matrix<double, 3, 6> J = JetJacobianAa(x, &value);
  ASSERT_TRUE(J.allFinite());
  // ∂(R(w)·p)/∂w at w = 0 is −[p]×, ∂/∂p is I: exact in the Taylor branch.
  Eigen::Matrix3d minus_hat_p;
  minus_hat_p << 0, p.z(), -p.y(), -p.z(), 0, p.x(), p.y(), -p.x(), 0;
  EXPECT_EQ(J.leftCols<3>(), minus_hat_p);
  EXPECT_EQ(J.rightCols<3>(), Eigen::Matrix3d::Identity());
  EXPECT_EQ(value, p);
  // The matrix form too.
  const Jet6 aa[3] = {Jet6(0.0, 0), Jet6(0.0, 1), Jet6(0.0, 2)};
  const Eigen::Matrix<Jet6, 3, 3> R = lightcap::AngleAxisToRotationMatrix(aa);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(R(r, c).v.allFinite());
  }
  EXPECT_EQ(R(1, 0).v(2), 1.0);  // ∂R/∂w_z at 0 = [e_z]×
  EXPECT_EQ(R(0, 1).v(2), -1.0);
}

TEST(RotationJetTest, AngleAxisRotatePointMatchesNumericAndCeres) {
  std::mt19937_64 rng = testing::TestRng();
  std::normal_distribution<double> normal(0.0, 1.0);
  // Random angles, and angles on both sides of the Taylor switch (θ² = 1e-6) and near π.
  for (int i = 0; i < 500; ++i) {
    Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
    axis.normalize();
    const double theta = i < 4 ? std::array<double, 4>{0.999e-3, 1.001e-3, 1e-7, 3.14159}[i]
                               : std::uniform_real_distribution<double>(0.0, 3.1)(rng);
    Eigen::Matrix<double, 6, 1> x;
    x << theta * axis, Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * 3.0;
    Eigen::Vector3d value;
    const Eigen::Matrix<double, 3, 6> J = JetJacobianAa(x, &value);
    SCOPED_TRACE(::testing::Message() << "theta = " << theta);
    ExpectColumnsNear(J, NumericJacobian<6>(RotateAa, x), 1e-6);
    // Ceres' implementation as an independent reference, run in long double: in double its derivatives lose
    // ~1e-10 at θ = 1e-7 (1 − cos θ cancels, then is scaled by ∂(w/θ)/∂w ~ 1/θ); long double's 2048× smaller ε
    // puts that below 1e-13, while ours (Taylor branch, no cancellation) is good to a few ε.
    using JetLd = ceres::Jet<long double, 6>;
    JetLd in[6], ceres_out[3];
    for (int j = 0; j < 6; ++j) in[j] = JetLd(static_cast<long double>(x(j)), j);
    ceres::AngleAxisRotatePoint(in, in + 3, ceres_out);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(value(r), static_cast<double>(ceres_out[r].a), 16 * kEps * x.tail<3>().norm());
      EXPECT_LE((J.row(r).transpose() - ceres_out[r].v.cast<double>()).norm(), 1e-12 * (1 + x.tail<3>().norm()));
    }
  }
}

TEST(RotationJetTest, QuaternionRotatePointMatchesNumeric) {
  std::mt19937_64 rng = testing::TestRng();
  std::normal_distribution<double> normal(0.0, 1.0);
  auto rotate = [](const Eigen::Matrix<double, 7, 1>& x) {
    Eigen::Vector3d out;
    lightcap::QuaternionRotatePoint(x.data(), x.data() + 4, out.data());
    return out;
  };
  for (int i = 0; i < 500; ++i) {
    Eigen::Matrix<double, 7, 1> x;
    for (int j = 0; j < 7; ++j) x(j) = normal(rng);
    Jet7 in[7], out[3];
    for (int j = 0; j < 7; ++j) in[j] = Jet7(x(j), j);
    lightcap::QuaternionRotatePoint(in, in + 4, out);
    Eigen::Matrix<double, 3, 7> J;
    for (int r = 0; r < 3; ++r) J.row(r) = out[r].v.transpose();
    ExpectColumnsNear(J, NumericJacobian<7>(rotate, x), 1e-6);
  }
}

}  // namespace
}  // namespace lightcap
