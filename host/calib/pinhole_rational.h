// Pinhole camera with OpenCV's rational distortion model (CALIB_RATIONAL_MODEL), for calibration.
#pragma once

namespace lightcap::calib {

// Pinhole + rational Brown–Conrady, OpenCV's 8-coefficient model (cv::calibrateCamera with CALIB_RATIONAL_MODEL).
// Parameter order (OpenCV): fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6, i.e. K then distCoeffs (k1, k2, p1, p2, k3, k4,
// k5, k6). With k4 = k5 = k6 = 0 it is PinholeBrownConrady. A point p_cam = (x, y, z) projects as
//   x' = x/z,  y' = y/z,  r² = x'² + y'²,
//   radial = (1 + k1·r² + k2·r⁴ + k3·r⁶) / (1 + k4·r² + k5·r⁴ + k6·r⁶)
//   x'' = x'·radial + 2·p1·x'·y' + p2·(r² + 2·x'²),  y'' = y'·radial + p1·(r² + 2·y'²) + 2·p2·x'·y'
//   u = fx·x'' + cx,  v = fy·y'' + cy
// (OpenCV's calib3d documentation). Wide-angle witness lenses (k1 ≈ −0.37 at 1080p, OpenCV's 3cams set) need the
// denominator: the 5-coefficient model leaves 0.34–0.52 px RMS there, this one 0.16–0.20 px.
//
// Domain: z > 1e-6·|p|, the denominator positive and the radial map r ↦ r·radial(r) increasing at the point:
//   N·D + 2r²·(N'·D − N·D') > 0 with N, D the numerator and denominator in s = r², N' = dN/ds, D' = dD/ds.
// Not yet a model of common/camera (CameraModel): calibration files cannot hold it (docs/calibration.md).
struct PinholeRational {
  static constexpr const char* kName = "pinhole_rational";
  static constexpr int kNumParams = 12;
  static constexpr int kNumDistortion = 8;
  static constexpr const char* kParamOrder = "fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6";
  static constexpr double kMinCosAngle = 1e-6;

  template <typename T>
  static bool Project(const T* params, const T* p_cam, T* uv) {
    const T& x = p_cam[0];
    const T& y = p_cam[1];
    const T& z = p_cam[2];
    if (!(z > T(0)) || !(z * z > T(kMinCosAngle * kMinCosAngle) * (x * x + y * y + z * z))) return false;
    const T xn = x / z;
    const T yn = y / z;
    const T& k1 = params[4];
    const T& k2 = params[5];
    const T& p1 = params[6];
    const T& p2 = params[7];
    const T& k3 = params[8];
    const T& k4 = params[9];
    const T& k5 = params[10];
    const T& k6 = params[11];
    const T x2 = xn * xn;
    const T y2 = yn * yn;
    const T xy = xn * yn;
    const T s = x2 + y2;
    const T num = T(1) + s * (k1 + s * (k2 + s * k3));
    const T den = T(1) + s * (k4 + s * (k5 + s * k6));
    if (!(den > T(0))) return false;
    const T dnum = k1 + s * (T(2) * k2 + s * (T(3) * k3));
    const T dden = k4 + s * (T(2) * k5 + s * (T(3) * k6));
    if (!(num * den + T(2) * s * (dnum * den - num * dden) > T(0))) return false;
    const T radial = num / den;
    const T xd = xn * radial + T(2) * p1 * xy + p2 * (s + T(2) * x2);
    const T yd = yn * radial + p1 * (s + T(2) * y2) + T(2) * p2 * xy;
    uv[0] = params[0] * xd + params[2];
    uv[1] = params[1] * yd + params[3];
    return true;
  }
};

}  // namespace lightcap::calib
