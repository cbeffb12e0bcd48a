// Pinhole + rational distortion: iterative undistortion and the radius where the model stops being valid.
#include "common/camera/pinhole_rational.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/camera/newton_undistort.h"
#include "common/camera/radial_fold.h"

namespace lightcap {
namespace {

// Grid of MaxValidRadius over the field angle atan(r) in [0, 90°): 0.18° per step.
constexpr int kFoldScanSteps = 512;

}  // namespace

Eigen::Matrix2d PinholeRational::DistortJacobian(const double* params, double x, double y) {
  const double s = x * x + y * y;
  const double num = Numerator(params, s);
  const double den = Denominator(params, s);
  const double dnum = params[4] + s * (2 * params[5] + s * 3 * params[8]);
  const double dden = params[9] + s * (2 * params[10] + s * 3 * params[11]);
  const double radial = num / den;
  const double dradial_ds = (dnum * den - num * dden) / (den * den);
  return camera_internal::PinholeDistortJacobian(radial, dradial_ds, params[6], params[7], x, y);
}

UnprojectStatus PinholeRational::Unproject(const double* params, const double* uv, double* bearing,
                                           const UnprojectOptions& options) {
  return camera_internal::NewtonUnproject<PinholeRational>(params, uv, bearing, options);
}

double PinholeRational::MaxValidRadius(const double* params) {
  const double t_max = std::acos(kMinCosAngle);
  const double t = camera_internal::FirstNonPositive(
      [params](double angle) {
        const double r = std::tan(angle);
        const double s = r * r;
        return std::min(Denominator(params, s), RadialSlope(params, s));
      },
      t_max, kFoldScanSteps);
  if (t >= t_max) return std::numeric_limits<double>::infinity();
  return std::tan(t);
}

}  // namespace lightcap
