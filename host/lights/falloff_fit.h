// Direction and fall-off of one spot light (DESIGN §2.5, docs/lights.md "Direction and fall-off").
//
// For the light at L seen by probes at P_i: y_i = B_i·‖P_i − L‖²/C(θ_i), C(θ) = α·θ² + 1, φ_i = ∠(l, P_i − L),
// I(φ) = k1·φ² + k2. Minimises Σ_i ((I(φ_i) − y_i)/σ_i)², σ_i = σ_rel·y_i, over the unit direction l (Ceres
// SphereManifold<3>), k1, k2 and L (with the prior of its triangulation covariance, so that the covariance of l, k
// carries the position's). Initialised in closed form: φ² ≈ 2 − 2·u·l makes y linear in (c0, c = −2k1·l).
// Saturated samples are left out (B is a lower bound).
//
//   FalloffResult f = FitFalloff(L, L_cov, samples, -0.05, {});
//   if (f.status == FalloffStatus::kOk) use(f.direction, f.k1, f.k2, f.BeamAngleRad());
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace lightcap::lights {

struct FalloffSample {
  Eigen::Vector3d probe_position_m = Eigen::Vector3d::Zero();  // P_i, world
  double theta_rad = 0.0;                                      // the blob's zenith angle in the probe camera
  double brightness_sum = 0.0;                                 // B_i
  bool saturated = false;
};

struct FalloffOptions {
  double brightness_sigma_rel = 0.01;  // σ of B/B
  int min_samples = 6;                 // unsaturated samples needed: 4 unknowns + 2 dof for the χ² test
  double min_spread_deg = 1.0;         // the probe directions' smaller spread (gnomonic, 1σ) needed for l
  double chi2_z = 4.75;  // χ² band at the 1 − 10⁻⁶ quantile (standard-normal z, Wilson–Hilferty)
  bool Check(std::string* why) const;
};

enum class FalloffStatus { kOk, kOutsideModel, kDegenerate };
const char* FalloffStatusName(FalloffStatus status);  // "ok", "outside_model", "degenerate"

struct FalloffResult {
  FalloffStatus status = FalloffStatus::kDegenerate;
  std::vector<std::string> problems;
  bool has_estimate = false;  // direction, k1, k2 (and their σs) are set and finite
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double direction_sigma_rad = 0.0;  // √trace of the tangent covariance
  double k1 = 0.0, k2 = 0.0;
  Eigen::Matrix2d k_covariance = Eigen::Matrix2d::Zero();  // of (k1, k2)
  int num_samples = 0;                                     // used
  int num_saturated = 0;                                   // left out
  double chi2 = 0.0;
  int dof = 0;                    // samples − 4
  double rms_relative = 0;        // RMS of (I(φ_i) − y_i)/y_i
  std::vector<double> phi_rad;    // per input sample (saturated too) at the solution; 0 without an estimate
  std::vector<double> intensity;  // per input sample: y_i

  // Only meaningful with has_estimate and k1 < 0 < k2 (else 0).
  double CutoffHalfAngleRad() const;       // √(−k2/k1)
  double BeamAngleRad() const;             // 2·√(−k2/(2·k1))
  double CutoffHalfAngleSigmaRad() const;  // first-order from k_covariance
  double BeamAngleSigmaRad() const;
};

// `alpha` of C(θ); position_covariance of L (m², world; may be zero: L then held fixed).
FalloffResult FitFalloff(const Eigen::Vector3d& position_m, const Eigen::Matrix3d& position_covariance,
                         const std::vector<FalloffSample>& samples, double alpha, const FalloffOptions& options);

// The upper quantile of χ²(dof) at standard-normal z (Wilson–Hilferty).
double Chi2Upper(double dof, double z);

}  // namespace lightcap::lights
