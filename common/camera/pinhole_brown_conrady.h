// Pinhole camera with Brown–Conrady distortion, parameters and maths identical to OpenCV's calib3d.
#pragma once

#include <Eigen/Core>

#include "common/camera/unproject_status.h"

namespace lightcap {

// Pinhole + Brown–Conrady: OpenCV's 5-coefficient model (cv::projectPoints, cv::calibrateCamera).
// Parameter order (OpenCV): fx fy cx cy k1 k2 p1 p2 k3, i.e. the camera matrix K = [fx 0 cx; 0 fy cy; 0 0 1]
// (fx, fy, cx, cy in pixels) followed by OpenCV's distCoeffs (k1, k2, p1, p2, k3), unitless.
// Pixel coordinates are OpenCV's: (0, 0) is the centre of the top-left pixel, u right, v down.
//
// A point p_cam = (x, y, z) in the camera frame (OpenCV's: x right, y down, z forward) projects as
//   x' = x/z,  y' = y/z,  r² = x'² + y'²,  radial = 1 + k1·r² + k2·r⁴ + k3·r⁶
//   x'' = x'·radial + 2·p1·x'·y' + p2·(r² + 2·x'²)
//   y'' = y'·radial + p1·(r² + 2·y'²) + 2·p2·x'·y'
//   u = fx·x'' + cx,  v = fy·y'' + cy
// exactly as OpenCV's calib3d documentation ("Camera Calibration and 3D Reconstruction") and cv::projectPoints
// with a 5-element distCoeffs (tests/common/camera checks the agreement to 1e-9 px).
//
// Domain (where Project returns true and Unproject succeeds):
//  * z > kMinCosAngle·|p_cam|: in front of the camera and not grazing the image plane;
//  * the radial map r ↦ r·radial(r) is still increasing at the point: 1 + 3k1·r² + 5k2·r⁴ + 7k3·r⁶ > 0.
//    Past the first radius where it stops (MaxValidRadius, the "fold"), two rays land on the same pixel and the
//    polynomial no longer describes the lens. When that slope has a single positive root (every lens we know),
//    the local test equals r < MaxValidRadius. Tangential terms (|p| ~ 1e-3 or less) are left out of the test;
//    Unproject also requires det(∂(x'', y'')/∂(x', y')) > 0 at its solution.
struct PinholeBrownConrady {
  static constexpr const char* kName = "pinhole_brown_conrady";
  static constexpr int kNumParams = 9;
  static constexpr int kNumDistortion = 5;
  static constexpr const char* kParamOrder = "fx fy cx cy k1 k2 p1 p2 k3";
  // Smallest cos of the angle between a ray and the optical axis (≈ 89.99994°): |x'| < 1e6.
  static constexpr double kMinCosAngle = 1e-6;

  // Distortion of normalised coordinates (x', y') → (x'', y''), no domain check. params in kParamOrder.
  template <typename T>
  static void Distort(const T* params, const T& x, const T& y, T* xd, T* yd) {
    const T& k1 = params[4];
    const T& k2 = params[5];
    const T& p1 = params[6];
    const T& p2 = params[7];
    const T& k3 = params[8];
    const T x2 = x * x;
    const T y2 = y * y;
    const T xy = x * y;
    const T r2 = x2 + y2;
    const T radial = T(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
    *xd = x * radial + T(2) * p1 * xy + p2 * (r2 + T(2) * x2);
    *yd = y * radial + p1 * (r2 + T(2) * y2) + T(2) * p2 * xy;
  }

  // d(r·radial(r))/dr at r² = r2: 1 + 3k1·r² + 5k2·r⁴ + 7k3·r⁶. Positive inside the domain.
  template <typename T>
  static T RadialSlope(const T* params, const T& r2) {
    return T(1) + r2 * (T(3) * params[4] + r2 * (T(5) * params[5] + r2 * (T(7) * params[8])));
  }

  // ∂(x'', y'')/∂(x', y') of Distort at (x', y') = (x, y).
  static Eigen::Matrix2d DistortJacobian(const double* params, double x, double y);

  // The radial part of the domain at (x', y'): RadialSlope > 0 (Unproject's test at its solution).
  static bool InDomain(const double* params, double x, double y) { return RadialSlope(params, x * x + y * y) > 0; }

  // Projects p_cam (camera frame, any unit of length) to the pixel uv = (u, v). Returns false, leaving uv
  // untouched, outside the domain (see above). T is double or ceres::Jet; the derivatives are exact.
  //   const double params[9] = {1400, 1400, 960, 540, -0.28, 0.1, 1e-4, -1e-4, -0.02};
  //   const double p_cam[3] = {0.5, -0.2, 4.0};
  //   double uv[2];
  //   if (PinholeBrownConrady::Project(params, p_cam, uv)) { ... }
  template <typename T>
  static bool Project(const T* params, const T* p_cam, T* uv) {
    const T& x = p_cam[0];
    const T& y = p_cam[1];
    const T& z = p_cam[2];
    if (!(z > T(0)) || !(z * z > T(kMinCosAngle * kMinCosAngle) * (x * x + y * y + z * z))) return false;
    const T xn = x / z;
    const T yn = y / z;
    if (!(RadialSlope(params, xn * xn + yn * yn) > T(0))) return false;
    T xd, yd;
    Distort(params, xn, yn, &xd, &yd);
    uv[0] = params[0] * xd + params[2];
    uv[1] = params[1] * yd + params[3];
    return true;
  }

  // Pixel uv → unit bearing (camera frame, z > 0) of the ray that projects onto it. Undistorts by Newton's
  // method on (x', y') with the analytic Jacobian, started at the distorted coordinates and damped by
  // backtracking whenever a step does not reduce the reprojection error, so it converges over the whole
  // invertible image. Reports instead of guessing: kNotConverged (bearing = best iterate, residual_px says how
  // far it reprojects) when the error stays above options.tolerance_px, e.g. for a pixel outside the image of
  // the domain; kOutsideDomain (bearing NaN) when the only solution found lies past the fold.
  static UnprojectStatus Unproject(const double* params, const double* uv, double* bearing,
                                   const UnprojectOptions& options = {});

  // The first undistorted radius r = |(x', y')| where 1 + 3k1·r² + 5k2·r⁴ + 7k3·r⁶ reaches 0 (the fold), or
  // +infinity when it stays positive up to the kMinCosAngle limit (r = 1e6). Costs ~600 polynomial evaluations.
  static double MaxValidRadius(const double* params);
};

}  // namespace lightcap
