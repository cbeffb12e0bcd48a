// Rotations: angle-axis and quaternion maths templated on the scalar (ceres::Jet passes), distances, averages.
//
// Conventions used throughout this file:
//  * Angle-axis aa = θ·n: the unit axis n times the angle θ in radians (right-hand rule), θ = |aa|.
//  * A quaternion held in a plain array q[4] is ordered (w, x, y, z), as Ceres orders it. Eigen::Quaterniond
//    takes the same order in its constructor Quaterniond(w, x, y, z), but stores (x, y, z, w) in coeffs():
//    never pass q.coeffs().data() where this file expects (w, x, y, z).
//  * Matrices are Eigen's (R(row, col)). R rotates a vector of frame b into frame a when it is the rotation of
//    T_a_b (DESIGN §3).
//
// The templated functions use only +, -, *, /, sqrt, sin, cos and comparisons, brought in with `using std::…`
// so that argument-dependent lookup picks ceres::sqrt etc. for Jets; common/ does not depend on Ceres. Near a
// zero angle they switch to Taylor series, so values and derivatives stay finite (no sqrt(0) in a Jet).
// Ceres' ceres/rotation.h has functions of the same names (AngleAxisRotatePoint, QuaternionRotatePoint, …) that
// argument-dependent lookup finds for Jet arguments: where both headers are included, call these qualified,
// lightcap::AngleAxisRotatePoint(...), or the call is ambiguous.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace lightcap {

namespace rotation_internal {

// Below this θ² the Rodrigues ratios use their Taylor series to θ⁴. The first dropped terms are θ⁶/720
// (cos θ) and smaller, i.e. < 2e-21 here, and the dropped derivative terms are < θ⁵/120 ≈ 1e-17.
inline constexpr double kTaylorThetaSquared = 1e-6;

// Coefficients of Rodrigues' formula R(w) = c·I + a·[w]× + b·w·wᵀ for w = θ·n, given θ² = |w|²:
//   c = cos θ,  a = sin θ / θ,  b = (1 − cos θ) / θ² = ½·(sin(θ/2) / (θ/2))²  (no cancellation near 0).
template <typename T>
void RodriguesCoefficients(const T& theta2, T* c, T* a, T* b) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (theta2 < T(kTaylorThetaSquared)) {
    *c = T(1) - theta2 * (T(0.5) - theta2 * T(1.0 / 24.0));
    *a = T(1) - theta2 * (T(1.0 / 6.0) - theta2 * T(1.0 / 120.0));
    *b = T(0.5) - theta2 * (T(1.0 / 24.0) - theta2 * T(1.0 / 720.0));
    return;
  }
  const T theta = sqrt(theta2);
  const T half = T(0.5) * theta;
  const T sinc_half = sin(half) / half;
  *c = cos(theta);
  *a = sin(theta) / theta;
  *b = T(0.5) * sinc_half * sinc_half;
}

}  // namespace rotation_internal

// The rotation matrix of the angle-axis vector aa (radians): R = exp([aa]×), Rodrigues' formula.
// Exact at aa = 0 (R = I) and differentiable there for Jets.
template <typename T>
Eigen::Matrix<T, 3, 3> AngleAxisToRotationMatrix(const T aa[3]) {
  T c, a, b;
  rotation_internal::RodriguesCoefficients(aa[0] * aa[0] + aa[1] * aa[1] + aa[2] * aa[2], &c, &a, &b);
  Eigen::Matrix<T, 3, 3> R;
  R(0, 0) = c + b * aa[0] * aa[0];
  R(1, 1) = c + b * aa[1] * aa[1];
  R(2, 2) = c + b * aa[2] * aa[2];
  R(0, 1) = b * aa[0] * aa[1] - a * aa[2];
  R(1, 0) = b * aa[0] * aa[1] + a * aa[2];
  R(0, 2) = b * aa[0] * aa[2] + a * aa[1];
  R(2, 0) = b * aa[0] * aa[2] - a * aa[1];
  R(1, 2) = b * aa[1] * aa[2] - a * aa[0];
  R(2, 1) = b * aa[1] * aa[2] + a * aa[0];
  return R;
}

// out = R(aa)·p without forming R: out = c·p + a·(aa × p) + b·(aa·p)·aa. out may alias p.
//   double aa[3] = {0, 0, M_PI / 2}, p[3] = {1, 0, 0}, q[3];
//   AngleAxisRotatePoint(aa, p, q);  // q = (0, 1, 0)
template <typename T>
void AngleAxisRotatePoint(const T aa[3], const T p[3], T out[3]) {
  T c, a, b;
  rotation_internal::RodriguesCoefficients(aa[0] * aa[0] + aa[1] * aa[1] + aa[2] * aa[2], &c, &a, &b);
  const T w_cross_p[3] = {aa[1] * p[2] - aa[2] * p[1], aa[2] * p[0] - aa[0] * p[2], aa[0] * p[1] - aa[1] * p[0]};
  const T bw_dot_p = b * (aa[0] * p[0] + aa[1] * p[1] + aa[2] * p[2]);
  const T r[3] = {c * p[0] + a * w_cross_p[0] + bw_dot_p * aa[0], c * p[1] + a * w_cross_p[1] + bw_dot_p * aa[1],
                  c * p[2] + a * w_cross_p[2] + bw_dot_p * aa[2]};
  out[0] = r[0];
  out[1] = r[1];
  out[2] = r[2];
}

// out = R(q)·p for the quaternion q = (w, x, y, z) (array order w first, see the file comment). q need not be
// unit: it is normalised (it must be non-zero), so the result is the rotation of p by q/|q|. out may alias p.
//   out = p + 2/|q|²·(w·(v × p) + v × (v × p)),  v = (x, y, z).
template <typename T>
void QuaternionRotatePoint(const T q[4], const T p[3], T out[3]) {
  const T scale = T(2) / (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const T uv[3] = {q[2] * p[2] - q[3] * p[1], q[3] * p[0] - q[1] * p[2], q[1] * p[1] - q[2] * p[0]};
  const T uuv[3] = {q[2] * uv[2] - q[3] * uv[1], q[3] * uv[0] - q[1] * uv[2], q[1] * uv[1] - q[2] * uv[0]};
  const T r[3] = {p[0] + scale * (q[0] * uv[0] + uuv[0]), p[1] + scale * (q[0] * uv[1] + uuv[1]),
                  p[2] + scale * (q[0] * uv[2] + uuv[2])};
  out[0] = r[0];
  out[1] = r[1];
  out[2] = r[2];
}

// Unit quaternion of the angle-axis vector aa (radians): (cos(θ/2), sin(θ/2)·n). Exact at aa = 0.
Eigen::Quaterniond AngleAxisToQuaternion(const Eigen::Vector3d& aa);

// Angle-axis vector of q with θ in [0, π]: q and −q give the same result. q is normalised first (non-zero).
// Accurate near θ = 0 (uses atan2, not acos) and near θ = π, where the axis sign is arbitrary at exactly π.
Eigen::Vector3d QuaternionToAngleAxis(const Eigen::Quaterniond& q);

// Angle-axis vector of a rotation matrix (θ in [0, π]); R must be orthonormal with det +1.
Eigen::Vector3d RotationMatrixToAngleAxis(const Eigen::Matrix3d& R);

// Geodesic distance on SO(3): the angle in [0, π] (radians) of R_aᵀ·R_b. Computed as atan2(|sin|, cos) from the
// skew and trace parts, so it keeps absolute accuracy of a few ε near 0 and near π (acos would lose √ε).
double RotationAngle(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b);
// The same for quaternions: 2·atan2(|vec(q_a⁻¹·q_b)|, |w(q_a⁻¹·q_b)|); sign of either input irrelevant.
double RotationAngle(const Eigen::Quaterniond& q_a, const Eigen::Quaterniond& q_b);

// Chordal L2 mean of rotations: argmin_R Σ w_i·‖R − R_i‖_F², computed as in Markley, Cheng, Crassidis, Oshman,
// "Averaging Quaternions", JGCD 30(4), 2007: the eigenvector of M = Σ w_i·q_i·q_iᵀ (4×4) with the largest
// eigenvalue (‖R(q) − R(p)‖_F² = 8·(1 − (q·p)²), so the sign of each q_i does not matter).
// weights: empty (all 1) or one finite weight ≥ 0 per quaternion, not all 0.
// Returns nullopt, with the reason in *why when why is not null, for empty input, a weight count that does not
// match, a negative or non-finite weight, zero total weight, or a zero/non-finite quaternion. When the largest
// eigenvalue is repeated (e.g. two rotations 180° apart) the mean is not unique and one of them is returned.
std::optional<Eigen::Quaterniond> AverageRotations(const std::vector<Eigen::Quaterniond>& quaternions,
                                                   const std::vector<double>& weights = {}, std::string* why = nullptr);

// Options of RobustAverageRotations.
struct RobustRotationAverageOptions {
  int max_iterations = 1000;
  // Stop when the Weiszfeld step is shorter than this (radians).
  double step_tolerance_rad = 1e-12;
  // An input closer than this to the current estimate is left out of that step (the Weiszfeld weight 1/d_i
  // would be infinite); radians.
  double min_distance_rad = 1e-14;
  // True when usable; otherwise false and *why (if not null) says which field is wrong.
  bool Check(std::string* why) const;
};

// Result of RobustAverageRotations.
struct RobustRotationAverage {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // the geodesic L1 mean (unit)
  std::vector<double> residuals_rad;  // RotationAngle(rotation, q_i) for every input, in input order
  double cost_rad = 0;                // Σ w_i·residuals_rad[i]
  int iterations = 0;                 // Weiszfeld steps taken
  bool converged = false;             // the last step was shorter than step_tolerance_rad
};

// Geodesic L1 mean (median) of rotations: argmin_R Σ w_i·d(R, R_i), d = RotationAngle, by the Weiszfeld
// algorithm on SO(3) of Hartley, Aftab, Trumpf, "L1 rotation averaging using the Weiszfeld algorithm",
// CVPR 2011 (also Hartley, Trumpf, Dai, Li, "Rotation Averaging", IJCV 103, 2013), started from the
// chordal mean (AverageRotations):
//   v_i = log(R⁻¹·R_i),  Δ = Σ w_i·v_i/|v_i| / Σ w_i/|v_i|,  R ← R·exp(Δ),  until |Δ| < step_tolerance_rad.
// Each input pulls with a bounded force, so a minority of outliers moves the result little; callers reject
// outliers from residuals_rad (e.g. more than a few σ of the measurement noise) and may average again.
// Input rules and nullopt as AverageRotations, plus options that fail Check.
std::optional<RobustRotationAverage> RobustAverageRotations(const std::vector<Eigen::Quaterniond>& quaternions,
                                                            const std::vector<double>& weights = {},
                                                            const RobustRotationAverageOptions& options = {},
                                                            std::string* why = nullptr);

}  // namespace lightcap
