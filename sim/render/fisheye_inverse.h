// KannalaBrandtInverse: KannalaBrandt::Unproject with the model's limits computed once, for per-pixel loops.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/camera/kannala_brandt.h"
#include "common/camera/unproject_status.h"

namespace lightcap::sim {

// Pixel → unit bearing of a Kannala–Brandt camera (parameters fx fy cx cy k1 k2 k3 k4, common/camera), valid
// past 90°. Bearing() is KannalaBrandt::Unproject step for step — the same ThetaD / ThetaDSlope, Newton's method
// safeguarded by bisection on [0, θ_max), converged to UnprojectOptions{}.tolerance_px (1e-10 px), then one
// polishing Newton step (common/camera/kannala_brandt.cc as of this writing; keep the two in step) — except that
// θ_max = min(MaxValidTheta, π − 1e-4) is computed once in the constructor instead of on every call
// (MaxValidTheta costs ~600 polynomial evaluations, 30 % of a 24 MP probe render). tests/sim/render checks that
// both agree to 1e-12 on a dense sample, so the renderers stay exact about common's model.
class KannalaBrandtInverse {
 public:
  KannalaBrandtInverse() = default;
  // params: the 8 parameters, not copied: they must outlive this object.
  explicit KannalaBrandtInverse(const double* params)
      : p_(params),
        theta_max_(std::min(KannalaBrandt::MaxValidTheta(params),
                            std::numbers::pi - std::atan(std::sqrt(KannalaBrandt::kTaylorRatioSquared)))),
        thetad_max_(KannalaBrandt::ThetaD(params, theta_max_)) {}

  // The largest field angle (radians) Unproject reaches, and its θd.
  double theta_max() const { return theta_max_; }
  double thetad_max() const { return thetad_max_; }

  // Bearing of pixel (u, v); false (and NaN) where KannalaBrandt::Unproject would not return kConverged.
  bool Bearing(double u, double v, Eigen::Vector3d* b) const {
    const double mx = (u - p_[2]) / p_[0], my = (v - p_[3]) / p_[1];
    const double thetad = std::hypot(mx, my);
    if (thetad == 0) {
      *b = Eigen::Vector3d::UnitZ();
      return true;
    }
    if (!(thetad < thetad_max_)) {
      b->setConstant(std::numeric_limits<double>::quiet_NaN());
      return false;
    }
    const UnprojectOptions options;
    const double px_per_thetad = std::hypot(p_[0] * mx, p_[1] * my) / thetad;
    double lo = 0, hi = theta_max_;
    double theta = thetad < theta_max_ ? thetad : 0.5 * theta_max_;
    double f = KannalaBrandt::ThetaD(p_, theta) - thetad;
    double residual_px = std::abs(f) * px_per_thetad;
    int it = 0;
    for (; residual_px > options.tolerance_px && it < options.max_iterations; ++it) {
      if (f > 0) {
        hi = theta;
      } else {
        lo = theta;
      }
      double next = theta - f / KannalaBrandt::ThetaDSlope(p_, theta * theta);
      if (!(next > lo && next < hi)) next = lo + 0.5 * (hi - lo);
      if (next == theta) break;
      theta = next;
      f = KannalaBrandt::ThetaD(p_, theta) - thetad;
      residual_px = std::abs(f) * px_per_thetad;
    }
    // Converged: one more Newton step takes the iterate from ~tolerance to rounding level, kept if it helps.
    if (residual_px <= options.tolerance_px && residual_px > 0 && it < options.max_iterations) {
      const double polished = theta - f / KannalaBrandt::ThetaDSlope(p_, theta * theta);
      const double f_polished = KannalaBrandt::ThetaD(p_, polished) - thetad;
      if (std::abs(f_polished) < std::abs(f)) {
        theta = polished;
        residual_px = std::abs(f_polished) * px_per_thetad;
      }
    }
    if (!(residual_px <= options.tolerance_px)) {
      b->setConstant(std::numeric_limits<double>::quiet_NaN());
      return false;
    }
    const double sin_theta = std::sin(theta);
    *b = Eigen::Vector3d(sin_theta * mx / thetad, sin_theta * my / thetad, std::cos(theta));
    return true;
  }

 private:
  const double* p_ = nullptr;
  double theta_max_ = 0;
  double thetad_max_ = 0;
};

}  // namespace lightcap::sim
