// Direction and fall-off of one spot light: closed-form initialisation, Ceres on the sphere manifold, covariance.
#include "host/lights/falloff_fit.h"

#include <ceres/ceres.h>
#include <ceres/sphere_manifold.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "host/solve/solver_options.h"

namespace lightcap::lights {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// ((k1·φ² + k2) − B·‖P − L‖²/C)/σ with φ = ∠(l, P − L); parameters L (3), l (3, unit), k = (k1, k2).
struct FalloffCost {
  FalloffCost(const Eigen::Vector3d& p, double b_over_c, double sigma) : p_(p), b_over_c_(b_over_c), sigma_(sigma) {}
  template <typename T>
  bool operator()(const T* light, const T* l, const T* k, T* residual) const {
    using std::atan2;
    using std::sqrt;
    const T v[3] = {T(p_.x()) - light[0], T(p_.y()) - light[1], T(p_.z()) - light[2]};
    const T d2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    const T cr[3] = {l[1] * v[2] - l[2] * v[1], l[2] * v[0] - l[0] * v[2], l[0] * v[1] - l[1] * v[0]};
    const T s2 = cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2];
    const T c = l[0] * v[0] + l[1] * v[1] + l[2] * v[2];
    T phi2;
    if (s2 < T(1e-20) * c * c && c > T(0)) {
      phi2 = s2 / (c * c);  // on the axis: tan²φ ≈ φ², and no √0 in a Jet
    } else {
      const T phi = atan2(sqrt(s2), c);
      phi2 = phi * phi;
    }
    residual[0] = (k[0] * phi2 + k[1] - T(b_over_c_) * d2) / T(sigma_);
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& p, double b_over_c, double sigma) {
    return new ceres::AutoDiffCostFunction<FalloffCost, 1, 3, 3, 2>(new FalloffCost(p, b_over_c, sigma));
  }
  const Eigen::Vector3d p_;
  const double b_over_c_, sigma_;
};

// W·(L − L0), Wᵀ·W = Σ⁻¹ of the triangulation.
struct PositionPrior {
  PositionPrior(const Eigen::Vector3d& l0, const Eigen::Matrix3d& w) : l0_(l0), w_(w) {}
  template <typename T>
  bool operator()(const T* light, T* residual) const {
    const T d[3] = {light[0] - l0_.x(), light[1] - l0_.y(), light[2] - l0_.z()};
    for (int i = 0; i < 3; ++i) residual[i] = w_(i, 0) * d[0] + w_(i, 1) * d[1] + w_(i, 2) * d[2];
    return true;
  }
  const Eigen::Vector3d l0_;
  const Eigen::Matrix3d w_;
};

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

std::string Format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

// The closed-form start: y ≈ c0 + c·u (φ² ≈ 2 − 2u·l), else the brightness-weighted mean direction and k from
// linear least squares in φ².
bool Initialise(const std::vector<Eigen::Vector3d>& u, const std::vector<double>& y, Eigen::Vector3d* l, double* k1,
                double* k2) {
  const int m = static_cast<int>(u.size());
  Eigen::MatrixXd a(m, 4);
  Eigen::VectorXd rhs(m);
  for (int i = 0; i < m; ++i) {
    const double w = 1.0 / y[i];  // σ ∝ y: whitened rows
    a.row(i) << w, w * u[i].transpose();
    rhs(i) = 1.0;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() == 4) {
    const Eigen::Vector4d sol = qr.solve(rhs);
    const Eigen::Vector3d c = sol.tail<3>();
    if (c.allFinite() && c.norm() > 0) {
      *l = c.normalized();
      *k1 = -0.5 * c.norm();
      *k2 = sol(0) - 2.0 * *k1;
      if (*k1 < 0 && *k2 > 0) return true;
    }
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < m; ++i) mean += y[i] * u[i];
  if (!(mean.norm() > 0)) return false;
  *l = mean.normalized();
  Eigen::MatrixXd b(m, 2);
  for (int i = 0; i < m; ++i) {
    const double phi = Angle(*l, u[i]);
    b.row(i) << phi * phi / y[i], 1.0 / y[i];
  }
  const Eigen::Vector2d k = b.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(m));
  *k1 = k(0);
  *k2 = k(1);
  return std::isfinite(*k1) && std::isfinite(*k2);
}

// The smaller standard deviation of the directions u_i in the gnomonic plane at their mean (radians).
double SmallerSpreadRad(const std::vector<Eigen::Vector3d>& u) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : u) mean += v;
  mean.normalize();
  const Eigen::Vector3d helper = std::abs(mean.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = mean.cross(helper).normalized(), e2 = mean.cross(e1);
  std::vector<Eigen::Vector2d> g;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& v : u) {
    if (!(v.dot(mean) > 1e-6)) continue;
    g.emplace_back(v.dot(e1) / v.dot(mean), v.dot(e2) / v.dot(mean));
    centre += g.back();
  }
  if (g.size() < 2) return 0.0;
  centre /= static_cast<double>(g.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : g) cov += (p - centre) * (p - centre).transpose();
  cov /= static_cast<double>(g.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  return std::atan(std::sqrt(std::max(0.0, es.eigenvalues()(0))));
}

}  // namespace

const char* FalloffStatusName(FalloffStatus status) {
  switch (status) {
    case FalloffStatus::kOk:
      return "ok";
    case FalloffStatus::kOutsideModel:
      return "outside_model";
    case FalloffStatus::kDegenerate:
      return "degenerate";
  }
  return "degenerate";
}

bool FalloffOptions::Check(std::string* why) const {
  auto fail = [&](const char* what) {
    if (why) *why = what;
    return false;
  };
  if (!(brightness_sigma_rel > 0) || !std::isfinite(brightness_sigma_rel))
    return fail("brightness_sigma_rel must be > 0");
  if (min_samples < 5) return fail("min_samples must be >= 5");
  if (!(min_spread_deg >= 0) || !std::isfinite(min_spread_deg)) return fail("min_spread_deg must be >= 0");
  if (!(chi2_z > 0) || !std::isfinite(chi2_z)) return fail("chi2_z must be > 0");
  return true;
}

double Chi2Upper(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

double FalloffResult::CutoffHalfAngleRad() const { return k1 < 0 && k2 > 0 ? std::sqrt(-k2 / k1) : 0.0; }
double FalloffResult::BeamAngleRad() const { return k1 < 0 && k2 > 0 ? 2.0 * std::sqrt(-k2 / (2.0 * k1)) : 0.0; }
double FalloffResult::CutoffHalfAngleSigmaRad() const {
  const double phi0 = CutoffHalfAngleRad();
  if (phi0 == 0.0) return 0.0;
  const Eigen::Vector2d g(-phi0 / (2.0 * k1), phi0 / (2.0 * k2));  // ∂φ0/∂(k1, k2)
  return std::sqrt(std::max(0.0, g.dot(k_covariance * g)));
}
double FalloffResult::BeamAngleSigmaRad() const { return std::sqrt(2.0) * CutoffHalfAngleSigmaRad(); }

FalloffResult FitFalloff(const Eigen::Vector3d& position_m, const Eigen::Matrix3d& position_covariance,
                         const std::vector<FalloffSample>& samples, double alpha, const FalloffOptions& options) {
  FalloffResult f;
  f.phi_rad.assign(samples.size(), 0.0);
  f.intensity.assign(samples.size(), 0.0);
  std::vector<int> used;
  std::vector<Eigen::Vector3d> u;
  std::vector<double> y;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const FalloffSample& s = samples[i];
    const double c = alpha * s.theta_rad * s.theta_rad + 1.0;
    const double d2 = (s.probe_position_m - position_m).squaredNorm();
    f.intensity[i] = c > 0 ? s.brightness_sum * d2 / c : 0.0;
    if (s.saturated) {
      ++f.num_saturated;
      continue;
    }
    if (!(c > 0) || !(s.brightness_sum > 0) || !(d2 > 0)) continue;
    used.push_back(static_cast<int>(i));
    u.push_back((s.probe_position_m - position_m).normalized());
    y.push_back(f.intensity[i]);
  }
  f.num_samples = static_cast<int>(used.size());
  if (f.num_samples < options.min_samples) {
    f.problems.push_back("fall-off: " + std::to_string(f.num_samples) + " unsaturated blobs (" +
                         std::to_string(f.num_saturated) + " saturated), need " + std::to_string(options.min_samples));
    return f;
  }
  const double spread_deg = SmallerSpreadRad(u) * kRadToDeg;
  if (spread_deg < options.min_spread_deg) {
    f.problems.push_back(
        Format("fall-off: the probes' directions from the light spread %.3f deg across (need %.1f deg): the beam "
               "direction and k1 are not both determined (probes on a line?)",
               spread_deg, options.min_spread_deg));
    return f;
  }
  double k[2];
  Eigen::Vector3d l;
  if (!Initialise(u, y, &l, &k[0], &k[1])) {
    f.problems.push_back("fall-off: no initial direction (all brightness zero?)");
    return f;
  }
  double light[3] = {position_m.x(), position_m.y(), position_m.z()};
  double dir[3] = {l.x(), l.y(), l.z()};
  ceres::Problem problem;
  for (std::size_t j = 0; j < used.size(); ++j) {
    const FalloffSample& s = samples[used[j]];
    const double c = alpha * s.theta_rad * s.theta_rad + 1.0;
    problem.AddResidualBlock(
        FalloffCost::Create(s.probe_position_m, s.brightness_sum / c, options.brightness_sigma_rel * y[j]), nullptr,
        light, dir, k);
  }
  const Eigen::LLT<Eigen::Matrix3d> llt(position_covariance);
  if (llt.info() == Eigen::Success && position_covariance.determinant() > 0) {
    const Eigen::Matrix3d w = Eigen::Matrix3d(llt.matrixL()).inverse();
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PositionPrior, 3, 3>(new PositionPrior(position_m, w)),
                             nullptr, light);
  } else {
    problem.AddParameterBlock(light, 3);
    problem.SetParameterBlockConstant(light);
  }
  problem.SetManifold(dir, new ceres::SphereManifold<3>());
  const ceres::Solver::Options solver = solve::DenseSolverOptions(ceres::DENSE_QR, 100, {1e-14, 1e-14, 1e-14});
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  const Eigen::Vector3d direction(dir[0], dir[1], dir[2]);
  if (!summary.IsSolutionUsable() || !direction.allFinite() || !std::isfinite(k[0]) || !std::isfinite(k[1])) {
    f.problems.push_back("fall-off: the solver failed (" + summary.message + ")");
    return f;
  }
  ceres::Covariance cov(solve::DenseCovarianceOptions(solve::CovarianceRank::kFull));
  const std::vector<std::pair<const double*, const double*>> blocks = {{dir, dir}, {k, k}};
  Eigen::Matrix<double, 2, 2, Eigen::RowMajor> c_dir, c_k;
  if (!cov.Compute(blocks, &problem) || !cov.GetCovarianceBlockInTangentSpace(dir, dir, c_dir.data()) ||
      !cov.GetCovarianceBlock(k, k, c_k.data()) || !c_dir.allFinite() || !c_k.allFinite()) {
    f.problems.push_back("fall-off: rank-deficient covariance (direction or fall-off not determined)");
    return f;
  }
  f.has_estimate = true;
  f.direction = direction.normalized();
  f.direction_sigma_rad = std::sqrt(std::max(0.0, c_dir.trace()));
  f.k1 = k[0];
  f.k2 = k[1];
  f.k_covariance = c_k;
  const Eigen::Vector3d light_solution(light[0], light[1], light[2]);
  double ss_rel = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    f.phi_rad[i] = Angle(f.direction, samples[i].probe_position_m - light_solution);
  }
  for (std::size_t j = 0; j < used.size(); ++j) {
    const double rel = (f.k1 * f.phi_rad[used[j]] * f.phi_rad[used[j]] + f.k2 - y[j]) / y[j];
    ss_rel += rel * rel;
  }
  f.rms_relative = std::sqrt(ss_rel / used.size());
  f.chi2 = 2.0 * summary.final_cost;
  f.dof = f.num_samples - 4;
  f.status = FalloffStatus::kOk;
  if (!(f.k1 < 0) || !(f.k2 > 0)) {
    f.status = FalloffStatus::kOutsideModel;
    f.problems.push_back(
        Format("fall-off: k1 = %.6g, k2 = %.6g: no cut-off (the model needs k1 < 0 < k2)", f.k1, f.k2));
  }
  const double limit = Chi2Upper(f.dof, options.chi2_z);
  if (f.chi2 > limit) {
    f.status = FalloffStatus::kOutsideModel;
    f.problems.push_back(
        Format("fall-off: chi2 %.1f for %.0f degrees of freedom (limit %.1f): the profile is not k1*phi^2 + k2 at the "
               "stated brightness sigma",
               f.chi2, f.dof, limit));
  }
  return f;
}

}  // namespace lightcap::lights
