// Pinhole camera with OpenCV's rational distortion model (CALIB_RATIONAL_MODEL), maths identical to calib3d.
#pragma once

#include <Eigen/Core>

#include "common/camera/unproject_status.h"

namespace lightcap {

// Pinhole + rational Brown–Conrady, OpenCV's 8-coefficient model (cv::calibrateCamera with CALIB_RATIONAL_MODEL,
// cv::projectPoints with an 8-element distCoeffs). Parameter order (OpenCV): fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6,
// i.e. K = [fx 0 cx; 0 fy cy; 0 0 1] then distCoeffs (k1, k2, p1, p2, k3, k4, k5, k6). With k4 = k5 = k6 = 0 it is
// PinholeBrownConrady. Pixel and camera frames as PinholeBrownConrady's. A point p_cam = (x, y, z) projects as
//   x' = x/z,  y' = y/z,  s = r² = x'² + y'²,  N(s) = 1 + k1·s + k2·s² + k3·s³,  D(s) = 1 + k4·s + k5·s² + k6·s³
//   radial = N / D
//   x'' = x'·radial + 2·p1·x'·y' + p2·(r² + 2·x'²),  y'' = y'·radial + p1·(r² + 2·y'²) + 2·p2·x'·y'
//   u = fx·x'' + cx,  v = fy·y'' + cy
// (OpenCV's calib3d documentation; tests/common/camera checks cv::projectPoints to 1e-9 px). Wide-angle witness
// lenses (k1 ≈ −0.37 at 1080p, OpenCV's 3cams set) need the denominator: the 5-coefficient model leaves
// 0.34–0.52 px RMS there, this one 0.16–0.20 px.
//
// Domain (where Project returns true and Unproject succeeds):
//  * z > kMinCosAngle·|p_cam|, as PinholeBrownConrady;
//  * D(s) > 0: past a pole of the denominator the model has no meaning;
//  * the radial map r ↦ r·N/D increasing at the point: its derivative is RadialSlope / D² with
//    RadialSlope = N·D + 2s·(N'·D − N·D') (N' = dN/ds, D' = dD/ds), so RadialSlope > 0. MaxValidRadius is the
//    first radius where D or RadialSlope reaches 0. Tangential terms are left out, as for PinholeBrownConrady;
//    Unproject also requires det(∂(x'', y'')/∂(x', y')) > 0 at its solution.
struct PinholeRational {
  static constexpr const char* kName = "pinhole_rational";
  static constexpr int kNumParams = 12;
  static constexpr int kNumDistortion = 8;
  static constexpr const char* kParamOrder = "fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6";
  static constexpr double kMinCosAngle = 1e-6;

  // N(s) and D(s) of the radial factor, s = r².
  template <typename T>
  static T Numerator(const T* params, const T& s) {
    return T(1) + s * (params[4] + s * (params[5] + s * params[8]));
  }
  template <typename T>
  static T Denominator(const T* params, const T& s) {
    return T(1) + s * (params[9] + s * (params[10] + s * params[11]));
  }

  // N·D + 2s·(N'·D − N·D'): D² times d(r·N/D)/dr. Positive inside the domain (with D > 0).
  template <typename T>
  static T RadialSlope(const T* params, const T& s) {
    const T num = Numerator(params, s);
    const T den = Denominator(params, s);
    const T dnum = params[4] + s * (T(2) * params[5] + s * (T(3) * params[8]));
    const T dden = params[9] + s * (T(2) * params[10] + s * (T(3) * params[11]));
    return num * den + T(2) * s * (dnum * den - num * dden);
  }

  // Distortion of normalised coordinates (x', y') → (x'', y''), no domain check. params in kParamOrder.
  template <typename T>
  static void Distort(const T* params, const T& x, const T& y, T* xd, T* yd) {
    const T& p1 = params[6];
    const T& p2 = params[7];
    const T x2 = x * x;
    const T y2 = y * y;
    const T xy = x * y;
    const T s = x2 + y2;
    const T radial = Numerator(params, s) / Denominator(params, s);
    *xd = x * radial + T(2) * p1 * xy + p2 * (s + T(2) * x2);
    *yd = y * radial + p1 * (s + T(2) * y2) + T(2) * p2 * xy;
  }

  // The radial part of the domain at (x', y'): D > 0 and RadialSlope > 0.
  template <typename T>
  static bool InDomain(const T* params, const T& x, const T& y) {
    const T s = x * x + y * y;
    return Denominator(params, s) > T(0) && RadialSlope(params, s) > T(0);
  }

  // ∂(x'', y'')/∂(x', y') of Distort at (x', y') = (x, y).
  static Eigen::Matrix2d DistortJacobian(const double* params, double x, double y);

  // Projects p_cam (camera frame, any unit of length) to the pixel uv. Returns false, leaving uv untouched,
  // outside the domain (see above). T is double or ceres::Jet; the derivatives are exact.
  template <typename T>
  static bool Project(const T* params, const T* p_cam, T* uv) {
    const T& x = p_cam[0];
    const T& y = p_cam[1];
    const T& z = p_cam[2];
    if (!(z > T(0)) || !(z * z > T(kMinCosAngle * kMinCosAngle) * (x * x + y * y + z * z))) return false;
    const T xn = x / z;
    const T yn = y / z;
    if (!InDomain(params, xn, yn)) return false;
    T xd, yd;
    Distort(params, xn, yn, &xd, &yd);
    uv[0] = params[0] * xd + params[2];
    uv[1] = params[1] * yd + params[3];
    return true;
  }

  // Pixel uv → unit bearing (camera frame, z > 0), with PinholeBrownConrady's method and status conventions:
  // damped Newton on (x', y') from the distorted coordinates; kNotConverged (best iterate, residual_px) when the
  // error stays above options.tolerance_px; kOutsideDomain (bearing NaN) when the solution lies past
  // MaxValidRadius (D ≤ 0 or the radial map decreasing) or det J ≤ 0.
  static UnprojectStatus Unproject(const double* params, const double* uv, double* bearing,
                                   const UnprojectOptions& options = {});

  // The first undistorted radius r where D(r²) or RadialSlope(r²) reaches 0, or +infinity when both stay
  // positive up to the kMinCosAngle limit (r = 1e6). Costs ~600 evaluations.
  static double MaxValidRadius(const double* params);
};

}  // namespace lightcap
