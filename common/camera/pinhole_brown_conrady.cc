// Pinhole + Brown–Conrady: iterative undistortion and the radius of the distortion fold.
#include "common/camera/pinhole_brown_conrady.h"

#include <cmath>
#include <limits>

#include "common/camera/newton_undistort.h"
#include "common/camera/radial_fold.h"

namespace lightcap {
namespace {

// Grid of MaxValidRadius over the field angle atan(r) in [0, 90°): 0.18° per step.
constexpr int kFoldScanSteps = 512;

}  // namespace

// ∂(x'', y'')/∂(x', y') of Distort.
Eigen::Matrix2d PinholeBrownConrady::DistortJacobian(const double* params, double x, double y) {
  const double k1 = params[4], k2 = params[5], p1 = params[6], p2 = params[7], k3 = params[8];
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2 * k2 + r2 * 3 * k3);
  return camera_internal::PinholeDistortJacobian(radial, dradial_dr2, p1, p2, x, y);
}

UnprojectStatus PinholeBrownConrady::Unproject(const double* params, const double* uv, double* bearing,
                                               const UnprojectOptions& options) {
  return camera_internal::NewtonUnproject<PinholeBrownConrady>(params, uv, bearing, options);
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
