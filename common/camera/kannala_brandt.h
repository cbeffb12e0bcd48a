// Kannala–Brandt fisheye camera, parameters as OpenCV's cv::fisheye, valid past 90° off-axis.
#pragma once

#include <cmath>

#include "common/camera/unproject_status.h"

namespace lightcap {

// Kannala–Brandt fisheye (Kannala & Brandt, "A generic camera model and calibration method for conventional,
// wide-angle, and fish-eye lenses", PAMI 2006), as OpenCV's cv::fisheye with skew alpha = 0.
// Parameter order (OpenCV cv::fisheye, skew 0): fx fy cx cy k1 k2 k3 k4, i.e. K = [fx 0 cx; 0 fy cy; 0 0 1]
// (pixels) followed by OpenCV's D = (k1, k2, k3, k4) (unitless, on θ in radians).
//
// A point p_cam = (x, y, z) in the camera frame (OpenCV's: x right, y down, z forward) projects as
//   ρ = hypot(x, y),  θ = atan2(ρ, z)   (angle to the optical axis, radians, in [0, π])
//   θd = θ·(1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸)
//   u = fx·θd·x/ρ + cx,  v = fy·θd·y/ρ + cy
// which equals cv::fisheye::projectPoints (OpenCV's fisheye module documentation) for z > 0, where OpenCV's
// θ = atan(|(x/z, y/z)|) is the same angle. Computing θ from the bearing with atan2 keeps the model valid past
// 90° (z ≤ 0), which a fisheye lens sees; atan(r) after dividing by z is not. As ρ → 0, θd/ρ → (1/z)·(1 − ρ²/3z²
// + …): a Taylor branch keeps values and Jet derivatives finite on the optical axis.
//
// Domain (where Project returns true and Unproject succeeds): p_cam ≠ 0, not within 1e-4 rad of straight back,
// and the map θ ↦ θd still increasing: dθd/dθ = 1 + 3k1·θ² + 5k2·θ⁴ + 7k3·θ⁶ + 9k4·θ⁸ > 0, i.e. θ below the
// first fold MaxValidTheta (≤ π). Project tests the slope at the point, which equals θ < MaxValidTheta when the
// slope has a single root on (0, π) (every lens we know); Unproject searches only [0, MaxValidTheta), and
// not the last 1e-4 rad before π either.
struct KannalaBrandt {
  static constexpr const char* kName = "kannala_brandt";
  static constexpr int kNumParams = 8;
  static constexpr int kNumDistortion = 4;
  static constexpr const char* kParamOrder = "fx fy cx cy k1 k2 k3 k4";
  // Below this (ρ/z)², Project uses the Taylor series of θ/ρ to (ρ/z)⁴; the first dropped term is (ρ/z)⁶/7.
  static constexpr double kTaylorRatioSquared = 1e-8;

  // θd(θ) = θ·(1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸); params in kParamOrder.
  template <typename T>
  static T ThetaD(const T* params, const T& theta) {
    const T theta2 = theta * theta;
    return theta * (T(1) + theta2 * (params[4] + theta2 * (params[5] + theta2 * (params[6] + theta2 * params[7]))));
  }

  // dθd/dθ at θ² = theta2: 1 + 3k1·θ² + 5k2·θ⁴ + 7k3·θ⁶ + 9k4·θ⁸. Positive inside the domain.
  template <typename T>
  static T ThetaDSlope(const T* params, const T& theta2) {
    return T(1) + theta2 * (T(3) * params[4] +
                            theta2 * (T(5) * params[5] + theta2 * (T(7) * params[6] + theta2 * (T(9) * params[7]))));
  }

  // Projects p_cam (camera frame, any unit of length; z may be ≤ 0 past 90°) to the pixel uv = (u, v).
  // Returns false, leaving uv untouched, outside the domain (see above). T is double or ceres::Jet.
  //   const double params[8] = {1700, 1700, 3000, 2000, 0.02, -0.005, 0.0008, -0.0001};
  //   const double p_cam[3] = {1.0, 0.0, -0.2};  // 101° off-axis
  //   double uv[2];
  //   if (KannalaBrandt::Project(params, p_cam, uv)) { ... }
  template <typename T>
  static bool Project(const T* params, const T* p_cam, T* uv) {
    using std::atan2;
    using std::sqrt;
    const T& x = p_cam[0];
    const T& y = p_cam[1];
    const T& z = p_cam[2];
    const T rho2 = x * x + y * y;
    T theta_over_rho;  // θ/ρ
    T theta2;          // θ²
    if (rho2 <= T(kTaylorRatioSquared) * z * z) {
      // Zero vector (0 ≤ 0), or within 1e-4 rad of the optical axis: forward is fine, backward is out.
      if (!(z > T(0))) return false;
      // atan(q)/q = 1 − q²/3 + q⁴/5 − …, q = ρ/z.
      const T q2 = rho2 / (z * z);
      theta_over_rho = (T(1) - q2 * (T(1.0 / 3.0) - q2 * T(0.2))) / z;
      theta2 = rho2 * theta_over_rho * theta_over_rho;
    } else {
      const T rho = sqrt(rho2);
      const T theta = atan2(rho, z);
      theta_over_rho = theta / rho;
      theta2 = theta * theta;
    }
    if (!(ThetaDSlope(params, theta2) > T(0))) return false;
    const T& k1 = params[4];
    const T& k2 = params[5];
    const T& k3 = params[6];
    const T& k4 = params[7];
    const T thetad_over_rho = theta_over_rho * (T(1) + theta2 * (k1 + theta2 * (k2 + theta2 * (k3 + theta2 * k4))));
    uv[0] = params[0] * thetad_over_rho * x + params[2];
    uv[1] = params[1] * thetad_over_rho * y + params[3];
    return true;
  }

  // Pixel uv → unit bearing (camera frame) of the ray that projects onto it, valid past 90° (bearing z < 0):
  //   θd = |((u − cx)/fx, (v − cy)/fy)|,  solve θd(θ) = θd for θ in [0, MaxValidTheta) by Newton's method
  //   safeguarded by bisection (θd(θ) increases there, so it always converges),
  //   bearing = (sin θ·mx/θd, sin θ·my/θd, cos θ) with (mx, my) the normalised pixel.
  // kOutsideDomain (bearing NaN) when θd ≥ θd(MaxValidTheta): no ray of the domain lands there.
  // kNotConverged (bearing = best iterate) only if options.max_iterations is too small.
  static UnprojectStatus Unproject(const double* params, const double* uv, double* bearing,
                                   const UnprojectOptions& options = {});
  // The same with the search limit given: theta_max = UnprojectThetaLimit(params), computed once by callers that
  // unproject many pixels of one camera (it costs ~600 polynomial evaluations).
  static UnprojectStatus Unproject(const double* params, const double* uv, double* bearing,
                                   const UnprojectOptions& options, double theta_max);
  // The largest field angle Unproject searches (radians): MaxValidTheta, and not the last 1e-4 rad before π that
  // Project refuses.
  static double UnprojectThetaLimit(const double* params);

  // The first θ in (0, π] (radians) where dθd/dθ reaches 0 (the fold), or π when the slope stays positive:
  // the model's largest valid field angle. Costs ~600 polynomial evaluations.
  static double MaxValidTheta(const double* params);
};

}  // namespace lightcap
