// Camera models with ceres::Jet: autodiff Jacobians of Project against central differences, domain for Jets.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "common/camera/kannala_brandt.h"
#include "common/camera/pinhole_brown_conrady.h"
#include "common/camera/pinhole_rational.h"
#include "tests/common/camera/camera_test_params.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kPi = std::numbers::pi;

// Variables: the point (3) then the model's parameters.
template <typename Model>
constexpr int kNumVars = 3 + Model::kNumParams;

template <typename Model, typename Scalar = double>
using VarVector = Eigen::Matrix<Scalar, kNumVars<Model>, 1>;
template <typename Model, typename Scalar = double>
using Jacobian = Eigen::Matrix<Scalar, 2, kNumVars<Model>>;

template <typename Model, typename Scalar>
Eigen::Matrix<Scalar, 2, 1> ProjectVars(const VarVector<Model, Scalar>& x) {
  Eigen::Matrix<Scalar, 2, 1> uv;
  EXPECT_TRUE(Model::Project(x.data() + 3, x.data(), uv.data())) << x.template cast<double>().transpose();
  return uv;
}

template <typename Model>
Jacobian<Model> JetJacobian(const VarVector<Model>& x, Eigen::Vector2d* value) {
  using JetT = ceres::Jet<double, kNumVars<Model>>;
  JetT vars[kNumVars<Model>];
  for (int j = 0; j < kNumVars<Model>; ++j) vars[j] = JetT(x(j), j);
  JetT uv[2];
  EXPECT_TRUE(Model::Project(vars + 3, vars, uv));
  Jacobian<Model> J;
  for (int i = 0; i < 2; ++i) {
    J.row(i) = uv[i].v.transpose();
    (*value)(i) = uv[i].a;
  }
  return J;
}

// Central differences of the model run in long double (the templates accept it), h_j = ε_ld^(1/3)·max(1, |x_j|)
// ≈ 5e-7·max(1, |x_j|). Their error is truncation, O(h²·f‴) ≈ 1e-12 relative here, plus the rounding of the
// difference quotient, ≤ 8·ε_ld·(|uv| + 1)/h_j (≈ 5e-9 px per unit at 3000 px). The comparison allows 1e-6
// relative per column plus that rounding floor, which matters only for columns that are nearly zero at the
// point (∂u/∂k4 ∝ θ⁹ near the axis); long double keeps the floor ~2000× below what double differences allow.
template <typename Model>
void NumericJacobian(const VarVector<Model>& x, Jacobian<Model>* J, Eigen::Matrix<double, 1, kNumVars<Model>>* floor) {
  using Ld = long double;
  const VarVector<Model, Ld> x_ld = x.template cast<Ld>();
  const Ld uv_scale = ProjectVars<Model, Ld>(x_ld).norm() + 1;
  for (int j = 0; j < kNumVars<Model>; ++j) {
    const Ld h = std::cbrt(std::numeric_limits<Ld>::epsilon()) * std::max<Ld>(1, std::abs(x_ld(j)));
    VarVector<Model, Ld> plus = x_ld, minus = x_ld;
    plus(j) += h;
    minus(j) -= h;
    const Eigen::Matrix<Ld, 2, 1> difference = ProjectVars<Model, Ld>(plus) - ProjectVars<Model, Ld>(minus);
    J->col(j) = (difference / (plus(j) - minus(j))).template cast<double>();
    (*floor)(j) = static_cast<double>(8 * std::numeric_limits<Ld>::epsilon() * uv_scale / h);
  }
}

template <typename Model>
void ExpectJacobianMatchesNumeric(const VarVector<Model>& x) {
  Eigen::Vector2d value;
  const Jacobian<Model> J = JetJacobian<Model>(x, &value);
  ASSERT_TRUE(J.allFinite()) << "x = " << x.transpose();
  const Eigen::Vector2d plain = ProjectVars<Model, double>(x);
  // The Jet's value part is the double projection up to rounding: Jet division multiplies by 1/b, so each of
  // the ~15 operations may round differently; 32ε·|uv| bounds that.
  EXPECT_LE((value - plain).norm(), 32 * kEps * plain.norm());
  Jacobian<Model> numeric;
  Eigen::Matrix<double, 1, kNumVars<Model>> floor;
  NumericJacobian<Model>(x, &numeric, &floor);
  for (int j = 0; j < kNumVars<Model>; ++j) {
    ASSERT_LE((J.col(j) - numeric.col(j)).norm(), 1e-6 * numeric.col(j).norm() + floor(j))
        << "variable " << j << ", x = " << x.transpose() << "\nautodiff " << J.col(j).transpose() << "\nnumeric  "
        << numeric.col(j).transpose();
  }
}

TEST(CameraJetTest, PinholeJacobianMatchesCentralDifferences) {
  std::mt19937_64 rng = testing::TestRng();
  // Points over the witness camera's field of view (|x'| ≤ 0.75, |y'| ≤ 0.42 reach the image corners).
  std::uniform_real_distribution<double> xn(-0.75, 0.75), yn(-0.42, 0.42), depth(0.5, 20);
  VarVector<PinholeBrownConrady> x;
  for (int i = 0; i < 1000; ++i) {
    const double z = depth(rng);
    x << (i == 0 ? 0.0 : xn(rng)) * z, (i == 0 ? 0.0 : yn(rng)) * z, z,
        Eigen::Map<const Eigen::Matrix<double, 9, 1>>(testing::kWitnessParams.data());
    ExpectJacobianMatchesNumeric<PinholeBrownConrady>(x);
  }
}

TEST(CameraJetTest, FisheyeJacobianMatchesCentralDifferencesPast90DegreesAndOnAxis) {
  std::mt19937_64 rng = testing::TestRng();
  std::uniform_real_distribution<double> theta_of(0, 110 * kPi / 180), phi_of(-kPi, kPi), d_of(0.5, 20);
  for (const auto& params : {testing::kProbeParams, testing::kRosFisheyeParams}) {
    VarVector<KannalaBrandt> x;
    const auto params_vec = Eigen::Map<const Eigen::Matrix<double, 8, 1>>(params.data());
    // On the optical axis (Taylor branch, ρ = 0 where sqrt would give NaN derivatives), next to the branch
    // switch at ρ/z = 1e-4, then random points to 110° off-axis.
    for (const double q : {0.0, 1e-12, 0.99e-4, 1.01e-4}) {
      x << 0.6 * q * 2.0, -0.8 * q * 2.0, 2.0, params_vec;
      ExpectJacobianMatchesNumeric<KannalaBrandt>(x);
    }
    for (int i = 0; i < 1000; ++i) {
      const double theta = theta_of(rng), phi = phi_of(rng), d = d_of(rng);
      x << d * std::sin(theta) * std::cos(phi), d * std::sin(theta) * std::sin(phi), d * std::cos(theta), params_vec;
      ExpectJacobianMatchesNumeric<KannalaBrandt>(x);
    }
  }
}

TEST(CameraJetTest, RationalJacobianMatchesCentralDifferences) {
  std::mt19937_64 rng = testing::TestRng();
  // Points over the rational witness's field of view (|x'| ≤ 1.0, |y'| ≤ 0.55 reach its image corners).
  std::uniform_real_distribution<double> xn(-1.0, 1.0), yn(-0.55, 0.55), depth(0.5, 20);
  VarVector<PinholeRational> x;
  for (int i = 0; i < 1000; ++i) {
    const double z = depth(rng);
    x << (i == 0 ? 0.0 : xn(rng)) * z, (i == 0 ? 0.0 : yn(rng)) * z, z,
        Eigen::Map<const Eigen::Matrix<double, 12, 1>>(testing::kRationalParams.data());
    ExpectJacobianMatchesNumeric<PinholeRational>(x);
  }
}

TEST(CameraJetTest, JetsSeeTheSameDomain) {
  using Jet = ceres::Jet<double, 3>;
  const double* k = testing::kProbeParams.data();
  const Jet params[8] = {Jet(k[0]), Jet(k[1]), Jet(k[2]), Jet(k[3]), Jet(k[4]), Jet(k[5]), Jet(k[6]), Jet(k[7])};
  Jet uv[2];
  const Jet zero[3] = {Jet(0.0, 0), Jet(0.0, 1), Jet(0.0, 2)};
  EXPECT_FALSE(KannalaBrandt::Project(params, zero, uv));
  const double theta = KannalaBrandt::MaxValidTheta(k) + 1e-6;
  const Jet past[3] = {Jet(std::sin(theta), 0), Jet(0.0, 1), Jet(std::cos(theta), 2)};
  EXPECT_FALSE(KannalaBrandt::Project(params, past, uv));
  const double* w = testing::kWitnessParams.data();
  Jet pinhole[9];
  for (int i = 0; i < 9; ++i) pinhole[i] = Jet(w[i]);
  const Jet behind[3] = {Jet(0.1, 0), Jet(0.1, 1), Jet(-1.0, 2)};
  EXPECT_FALSE(PinholeBrownConrady::Project(pinhole, behind, uv));
}

}  // namespace
}  // namespace lightcap
