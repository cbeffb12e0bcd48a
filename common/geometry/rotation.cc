// Rotations: conversions, geodesic distance, chordal and geodesic-L1 averages (see rotation.h).
#include "common/geometry/rotation.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace lightcap {
namespace {

void SetWhy(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
}

// The common input rules of the two averages.
bool CheckAverageInput(const std::vector<Eigen::Quaterniond>& quaternions, const std::vector<double>& weights,
                       std::string* why) {
  if (quaternions.empty()) {
    SetWhy(why, "no rotations to average");
    return false;
  }
  if (!weights.empty() && weights.size() != quaternions.size()) {
    SetWhy(why, std::to_string(weights.size()) + " weights for " + std::to_string(quaternions.size()) +
                    " rotations (give one weight per rotation, or none)");
    return false;
  }
  double total = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || weights[i] < 0) {
      SetWhy(why, "weight " + std::to_string(i) + " is " + std::to_string(weights[i]) + " (must be finite, >= 0)");
      return false;
    }
    total += weights[i];
  }
  if (!weights.empty() && !(total > 0)) {
    SetWhy(why, "all weights are 0");
    return false;
  }
  for (size_t i = 0; i < quaternions.size(); ++i) {
    const double n = quaternions[i].coeffs().norm();
    if (!std::isfinite(n) || !(n > 0)) {
      SetWhy(why, "quaternion " + std::to_string(i) + " is zero or not finite");
      return false;
    }
  }
  return true;
}

double WeightOf(const std::vector<double>& weights, size_t i) { return weights.empty() ? 1.0 : weights[i]; }

}  // namespace

Eigen::Quaterniond AngleAxisToQuaternion(const Eigen::Vector3d& aa) {
  const double theta2 = aa.squaredNorm();
  double w, k;  // q = (w, k·aa) with k = sin(θ/2)/θ
  if (theta2 < rotation_internal::kTaylorThetaSquared) {
    // cos(θ/2) = 1 − θ²/8 + θ⁴/384,  sin(θ/2)/θ = 1/2 − θ²/48 + θ⁴/3840; dropped terms < 1e-20.
    w = 1.0 - theta2 * (1.0 / 8.0 - theta2 / 384.0);
    k = 0.5 - theta2 * (1.0 / 48.0 - theta2 / 3840.0);
  } else {
    const double theta = std::sqrt(theta2);
    w = std::cos(0.5 * theta);
    k = std::sin(0.5 * theta) / theta;
  }
  return Eigen::Quaterniond(w, k * aa.x(), k * aa.y(), k * aa.z());
}

Eigen::Vector3d QuaternionToAngleAxis(const Eigen::Quaterniond& q_in) {
  const double n = q_in.coeffs().norm();
  double w = q_in.w() / n;
  Eigen::Vector3d v = q_in.vec() / n;
  if (w < 0) {  // q and −q are the same rotation; pick the one with θ in [0, π]
    w = -w;
    v = -v;
  }
  const double s = v.norm();  // sin(θ/2)
  // θ/s → 2/w as s → 0.
  if (s < std::numeric_limits<double>::min()) return 2.0 / w * v;
  return (2.0 * std::atan2(s, w) / s) * v;
}

Eigen::Vector3d RotationMatrixToAngleAxis(const Eigen::Matrix3d& R) {
  // Eigen's matrix → quaternion conversion picks the largest diagonal term (Shepperd), stable at every angle.
  return QuaternionToAngleAxis(Eigen::Quaterniond(R));
}

double RotationAngle(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b) {
  const Eigen::Matrix3d R = R_a.transpose() * R_b;
  // R − Rᵀ = 2·sin θ·[n]×,  trace R = 1 + 2·cos θ.
  const Eigen::Vector3d sin_axis(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * sin_axis.norm(), 0.5 * (R.trace() - 1.0));
}

double RotationAngle(const Eigen::Quaterniond& q_a, const Eigen::Quaterniond& q_b) {
  const Eigen::Quaterniond q = q_a.normalized().conjugate() * q_b.normalized();
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

std::optional<Eigen::Quaterniond> AverageRotations(const std::vector<Eigen::Quaterniond>& quaternions,
                                                   const std::vector<double>& weights, std::string* why) {
  if (!CheckAverageInput(quaternions, weights, why)) return std::nullopt;
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (size_t i = 0; i < quaternions.size(); ++i) {
    const Eigen::Vector4d q = quaternions[i].coeffs().normalized();  // (x, y, z, w): the order does not matter
    M += WeightOf(weights, i) * q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(M);
  if (solver.info() != Eigen::Success) {
    SetWhy(why, "eigen decomposition of the quaternion scatter matrix failed");
    return std::nullopt;
  }
  const Eigen::Vector4d top = solver.eigenvectors().col(3);  // eigenvalues are sorted increasingly
  Eigen::Quaterniond mean(top(3), top(0), top(1), top(2));
  if (mean.w() < 0) mean.coeffs() = -mean.coeffs();
  mean.normalize();
  return mean;
}

bool RobustRotationAverageOptions::Check(std::string* why) const {
  if (max_iterations < 1) {
    SetWhy(why, "max_iterations must be >= 1, got " + std::to_string(max_iterations));
    return false;
  }
  if (!(step_tolerance_rad > 0) || !std::isfinite(step_tolerance_rad)) {
    SetWhy(why, "step_tolerance_rad must be finite and > 0");
    return false;
  }
  if (!(min_distance_rad > 0) || !std::isfinite(min_distance_rad)) {
    SetWhy(why, "min_distance_rad must be finite and > 0");
    return false;
  }
  return true;
}

std::optional<RobustRotationAverage> RobustAverageRotations(const std::vector<Eigen::Quaterniond>& quaternions,
                                                            const std::vector<double>& weights,
                                                            const RobustRotationAverageOptions& options,
                                                            std::string* why) {
  if (!options.Check(why)) return std::nullopt;
  std::optional<Eigen::Quaterniond> start = AverageRotations(quaternions, weights, why);
  if (!start) return std::nullopt;

  std::vector<Eigen::Quaterniond> unit(quaternions.size());
  for (size_t i = 0; i < quaternions.size(); ++i) unit[i] = quaternions[i].normalized();

  RobustRotationAverage result;
  result.rotation = *start;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    Eigen::Vector3d numerator = Eigen::Vector3d::Zero();
    double denominator = 0;
    const Eigen::Quaterniond inverse = result.rotation.conjugate();
    for (size_t i = 0; i < unit.size(); ++i) {
      const Eigen::Vector3d v = QuaternionToAngleAxis(inverse * unit[i]);  // log(R⁻¹·R_i), at R
      const double d = v.norm();
      if (d < options.min_distance_rad) continue;
      numerator += (WeightOf(weights, i) / d) * v;
      denominator += WeightOf(weights, i) / d;
    }
    result.iterations = iteration + 1;
    if (!(denominator > 0)) {  // every input sits on the estimate: it is the median
      result.converged = true;
      break;
    }
    const Eigen::Vector3d step = numerator / denominator;
    result.rotation = (result.rotation * AngleAxisToQuaternion(step)).normalized();
    if (step.norm() < options.step_tolerance_rad) {
      result.converged = true;
      break;
    }
  }
  if (result.rotation.w() < 0) result.rotation.coeffs() = -result.rotation.coeffs();

  result.residuals_rad.resize(unit.size());
  result.cost_rad = 0;
  for (size_t i = 0; i < unit.size(); ++i) {
    result.residuals_rad[i] = RotationAngle(result.rotation, unit[i]);
    result.cost_rad += WeightOf(weights, i) * result.residuals_rad[i];
  }
  return result;
}

}  // namespace lightcap
