// Pinhole + Brown–Conrady: iterative undistortion and the radius of the distortion fold.
#include "common/camera/pinhole_brown_conrady.h"

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "common/camera/radial_fold.h"

namespace lightcap {
namespace {

// Grid of MaxValidRadius over the field angle atan(r) in [0, 90°): 0.18° per step.
constexpr int kFoldScanSteps = 512;
// Halvings of a Newton step before the iteration gives up improving (2^-40 ≈ 1e-12 of the step).
constexpr int kMaxBacktracks = 40;

// ∂(x'', y'')/∂(x', y') of Distort.
Eigen::Matrix2d DistortJacobian(const double* params, double x, double y) {
  const double k1 = params[4], k2 = params[5], p1 = params[6], p2 = params[7], k3 = params[8];
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2 * k2 + r2 * 3 * k3);
  Eigen::Matrix2d J;
  J(0, 0) = radial + 2 * x * x * dradial_dr2 + 2 * p1 * y + 6 * p2 * x;
  J(0, 1) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
  J(1, 0) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
  J(1, 1) = radial + 2 * y * y * dradial_dr2 + 6 * p1 * y + 2 * p2 * x;
  return J;
}

// Distort(x) − target, in normalised coordinates.
Eigen::Vector2d Residual(const double* params, const Eigen::Vector2d& x, const Eigen::Vector2d& target) {
  double xd, yd;
  PinholeBrownConrady::Distort(params, x.x(), x.y(), &xd, &yd);
  return Eigen::Vector2d(xd - target.x(), yd - target.y());
}

// The length in pixels of a residual in normalised coordinates.
double Pixels(const double* params, const Eigen::Vector2d& residual) {
  return std::hypot(params[0] * residual.x(), params[1] * residual.y());
}

}  // namespace

UnprojectStatus PinholeBrownConrady::Unproject(const double* params, const double* uv, double* bearing,
                                               const UnprojectOptions& options) {
  if (!options.Check(nullptr)) return NoBearing(UnprojectCode::kInvalidArgument, bearing);
  UnprojectStatus status;
  const Eigen::Vector2d target((uv[0] - params[2]) / params[0], (uv[1] - params[3]) / params[1]);
  Eigen::Vector2d x = target;  // (x', y'); the distorted point is the usual start
  Eigen::Vector2d residual = Residual(params, x, target);
  double residual_px = Pixels(params, residual);
  // One damped Newton step; false when it cannot improve. Backtracking: the Newton direction descends
  // |residual|² wherever J is regular, so a short enough step always improves; none does only at a stationary
  // point (e.g. the fold, for a pixel with no solution).
  auto newton_step = [&]() {
    const Eigen::Matrix2d J = DistortJacobian(params, x.x(), x.y());
    const double det = J.determinant();
    if (!std::isfinite(det) || det == 0) return false;
    const Eigen::Vector2d step = -J.inverse() * residual;
    double scale = 1;
    for (int b = 0; b <= kMaxBacktracks; ++b, scale *= 0.5) {
      const Eigen::Vector2d x_try = x + scale * step;
      const Eigen::Vector2d residual_try = Residual(params, x_try, target);
      const double residual_try_px = Pixels(params, residual_try);
      if (residual_try_px < residual_px) {
        x = x_try;
        residual = residual_try;
        residual_px = residual_try_px;
        return true;
      }
    }
    return false;
  };
  while (residual_px > options.tolerance_px && status.iterations < options.max_iterations) {
    ++status.iterations;
    if (!newton_step()) break;
  }
  // Converged: one more step takes the quadratically converging iterate from ~tolerance to rounding level.
  if (residual_px <= options.tolerance_px && residual_px > 0 && status.iterations < options.max_iterations) {
    ++status.iterations;
    newton_step();
  }
  status.residual_px = residual_px;
  const double norm = std::sqrt(x.squaredNorm() + 1.0);
  bearing[0] = x.x() / norm;
  bearing[1] = x.y() / norm;
  bearing[2] = 1.0 / norm;
  if (!(residual_px <= options.tolerance_px)) {
    status.code = UnprojectCode::kNotConverged;
    return status;
  }
  const bool in_domain = RadialSlope(params, x.squaredNorm()) > 0 &&
                         DistortJacobian(params, x.x(), x.y()).determinant() > 0 && bearing[2] > kMinCosAngle;
  if (!in_domain) {
    status.code = UnprojectCode::kOutsideDomain;
    SetNaNBearing(bearing);
    return status;
  }
  status.code = UnprojectCode::kConverged;
  return status;
}

double PinholeBrownConrady::MaxValidRadius(const double* params) {
  const double t_max = std::acos(kMinCosAngle);
  const double t = camera_internal::FirstNonPositive(
      [params](double angle) {
        const double r = std::tan(angle);
        return RadialSlope(params, r * r);
      },
      t_max, kFoldScanSteps);
  if (t >= t_max) return std::numeric_limits<double>::infinity();
  return std::tan(t);
}

}  // namespace lightcap
