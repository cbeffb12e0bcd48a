// Kannala–Brandt fisheye: inversion of θ ↦ θd on the valid domain and the largest valid field angle.
#include "common/camera/kannala_brandt.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/camera/radial_fold.h"

namespace lightcap {
namespace {

// Grid of MaxValidTheta over θ in (0, π]: 0.35° per step.
constexpr int kFoldScanSteps = 512;

}  // namespace

double KannalaBrandt::MaxValidTheta(const double* params) {
  return camera_internal::FirstNonPositive([params](double theta) { return ThetaDSlope(params, theta * theta); },
                                           std::numbers::pi, kFoldScanSteps);
}

double KannalaBrandt::UnprojectThetaLimit(const double* params) {
  // Project also refuses the last 1e-4 rad around the backward axis (its Taylor branch); stay inside it too.
  return std::min(MaxValidTheta(params), std::numbers::pi - std::atan(std::sqrt(kTaylorRatioSquared)));
}

UnprojectStatus KannalaBrandt::Unproject(const double* params, const double* uv, double* bearing,
                                         const UnprojectOptions& options) {
  return Unproject(params, uv, bearing, options, UnprojectThetaLimit(params));
}

UnprojectStatus KannalaBrandt::Unproject(const double* params, const double* uv, double* bearing,
                                         const UnprojectOptions& options, double theta_max) {
  if (!options.Check(nullptr)) return NoBearing(UnprojectCode::kInvalidArgument, bearing);
  UnprojectStatus status;
  const double mx = (uv[0] - params[2]) / params[0];
  const double my = (uv[1] - params[3]) / params[1];
  const double thetad = std::hypot(mx, my);
  if (thetad == 0) {  // the principal point: the optical axis
    bearing[0] = 0;
    bearing[1] = 0;
    bearing[2] = 1;
    status.code = UnprojectCode::kConverged;
    return status;
  }
  if (!(thetad < ThetaD(params, theta_max))) return NoBearing(UnprojectCode::kOutsideDomain, bearing);
  // Pixels per unit of θd error along the ray's direction in the image.
  const double px_per_thetad = std::hypot(params[0] * mx, params[1] * my) / thetad;

  // f(θ) = θd(θ) − θd increases on [0, θ_max]: f(0) < 0 < f(θ_max). Keep a bracket [lo, hi] around the root.
  double lo = 0, hi = theta_max;
  double theta = thetad < theta_max ? thetad : 0.5 * theta_max;  // equidistant guess
  double f = ThetaD(params, theta) - thetad;
  double residual_px = std::abs(f) * px_per_thetad;
  while (residual_px > options.tolerance_px && status.iterations < options.max_iterations) {
    ++status.iterations;
    if (f > 0) {
      hi = theta;
    } else {
      lo = theta;
    }
    double next = theta - f / ThetaDSlope(params, theta * theta);
    if (!(next > lo && next < hi)) next = lo + 0.5 * (hi - lo);  // Newton left the bracket: bisect
    // The bracket has shrunk to one ulp.
    if (next == theta) break;
    theta = next;
    f = ThetaD(params, theta) - thetad;
    residual_px = std::abs(f) * px_per_thetad;
  }
  // Converged: one more Newton step takes the iterate from ~tolerance to rounding level, kept if it helps.
  if (residual_px <= options.tolerance_px && residual_px > 0 && status.iterations < options.max_iterations) {
    ++status.iterations;
    const double polished = theta - f / ThetaDSlope(params, theta * theta);
    const double f_polished = ThetaD(params, polished) - thetad;
    if (std::abs(f_polished) < std::abs(f)) {
      theta = polished;
      residual_px = std::abs(f_polished) * px_per_thetad;
    }
  }
  status.residual_px = residual_px;
  const double sin_theta = std::sin(theta);
  bearing[0] = sin_theta * mx / thetad;
  bearing[1] = sin_theta * my / thetad;
  bearing[2] = std::cos(theta);
  status.code = residual_px <= options.tolerance_px ? UnprojectCode::kConverged : UnprojectCode::kNotConverged;
  return status;
}

}  // namespace lightcap
