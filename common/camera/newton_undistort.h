// Undistortion by damped Newton iteration, shared by the pinhole models (Brown–Conrady and rational).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>

#include "common/camera/unproject_status.h"

namespace lightcap::camera_internal {

// Halvings of a Newton step before the iteration gives up improving (2^-40 ≈ 1e-12 of the step).
inline constexpr int kMaxBacktracks = 40;

// ∂(x'', y'')/∂(x', y') of x'' = x'·R + 2·p1·x'·y' + p2·(r² + 2·x'²), y'' = y'·R + p1·(r² + 2·y'²) + 2·p2·x'·y'
// at (x, y), for a radial factor R(r²) = `radial` with dR/d(r²) = `dradial_dr2`.
inline Eigen::Matrix2d PinholeDistortJacobian(double radial, double dradial_dr2, double p1, double p2, double x,
                                              double y) {
  Eigen::Matrix2d J;
  J(0, 0) = radial + 2 * x * x * dradial_dr2 + 2 * p1 * y + 6 * p2 * x;
  J(0, 1) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
  J(1, 0) = J(0, 1);
  J(1, 1) = radial + 2 * y * y * dradial_dr2 + 6 * p1 * y + 2 * p2 * x;
  return J;
}

// Pixel uv → unit bearing for a pinhole model whose normalised coordinates (x', y') are distorted by
// Model::Distort (params in the model's order, fx fy cx cy first), with ∂(x'', y'')/∂(x', y') from
// Model::DistortJacobian and the domain test Model::InDomain(params, x', y') (radial map increasing there, and
// whatever else the model requires). Newton's method on (x', y'), started at the distorted coordinates and
// damped by backtracking whenever a step does not reduce the reprojection error. Status conventions
// (unproject_status.h): kNotConverged with the best iterate and its residual when the error stays above
// options.tolerance_px; kOutsideDomain (bearing NaN) when the solution lies outside the model's domain, with
// det J ≤ 0 or grazing (z ≤ kMinCosAngle).
template <typename Model>
UnprojectStatus NewtonUnproject(const double* params, const double* uv, double* bearing,
                                const UnprojectOptions& options) {
  if (!options.Check(nullptr)) return NoBearing(UnprojectCode::kInvalidArgument, bearing);
  UnprojectStatus status;
  const Eigen::Vector2d target((uv[0] - params[2]) / params[0], (uv[1] - params[3]) / params[1]);
  const auto residual_of = [params, &target](const Eigen::Vector2d& x) {
    double xd, yd;
    Model::Distort(params, x.x(), x.y(), &xd, &yd);
    return Eigen::Vector2d(xd - target.x(), yd - target.y());
  };
  const auto pixels = [params](const Eigen::Vector2d& r) { return std::hypot(params[0] * r.x(), params[1] * r.y()); };
  Eigen::Vector2d x = target;  // (x', y'); the distorted point is the usual start
  Eigen::Vector2d residual = residual_of(x);
  double residual_px = pixels(residual);
  // One damped Newton step; false when it cannot improve. Backtracking: the Newton direction descends
  // |residual|² wherever J is regular, so a short enough step always improves; none does only at a stationary
  // point (e.g. the fold, for a pixel with no solution).
  auto newton_step = [&]() {
    const Eigen::Matrix2d J = Model::DistortJacobian(params, x.x(), x.y());
    const double det = J.determinant();
    if (!std::isfinite(det) || det == 0) return false;
    const Eigen::Vector2d step = -J.inverse() * residual;
    double scale = 1;
    for (int b = 0; b <= kMaxBacktracks; ++b, scale *= 0.5) {
      const Eigen::Vector2d x_try = x + scale * step;
      const Eigen::Vector2d residual_try = residual_of(x_try);
      const double residual_try_px = pixels(residual_try);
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
  const bool in_domain = Model::InDomain(params, x.x(), x.y()) &&
                         Model::DistortJacobian(params, x.x(), x.y()).determinant() > 0 &&
                         bearing[2] > Model::kMinCosAngle;
  if (!in_domain) {
    status.code = UnprojectCode::kOutsideDomain;
    SetNaNBearing(bearing);
    return status;
  }
  status.code = UnprojectCode::kConverged;
  return status;
}

}  // namespace lightcap::camera_internal
