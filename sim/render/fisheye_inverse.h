// KannalaBrandtInverse: KannalaBrandt::Unproject with the model's limits computed once, for per-pixel loops.
#pragma once

#include <Eigen/Core>
#include <limits>

#include "common/camera/kannala_brandt.h"
#include "common/camera/unproject_status.h"

namespace lightcap::sim {

// Pixel → unit bearing of a Kannala–Brandt camera (parameters fx fy cx cy k1 k2 k3 k4, common/camera), valid
// past 90°: KannalaBrandt::Unproject with its search limit (KannalaBrandt::UnprojectThetaLimit, ~600 polynomial
// evaluations, 30 % of a 24 MP probe render when done per pixel) computed once in the constructor.
class KannalaBrandtInverse {
 public:
  KannalaBrandtInverse() = default;
  // params: the 8 parameters, not copied: they must outlive this object.
  explicit KannalaBrandtInverse(const double* params)
      : p_(params),
        theta_max_(KannalaBrandt::UnprojectThetaLimit(params)),
        thetad_max_(KannalaBrandt::ThetaD(params, theta_max_)) {}

  // The largest field angle (radians) Unproject reaches, and its θd.
  double theta_max() const { return theta_max_; }
  double thetad_max() const { return thetad_max_; }

  // Bearing of pixel (u, v); false (and NaN) where KannalaBrandt::Unproject does not return kConverged.
  bool Bearing(double u, double v, Eigen::Vector3d* b) const {
    const double uv[2] = {u, v};
    if (KannalaBrandt::Unproject(p_, uv, b->data(), UnprojectOptions{}, theta_max_).ok()) return true;
    b->setConstant(std::numeric_limits<double>::quiet_NaN());
    return false;
  }

 private:
  const double* p_ = nullptr;
  double theta_max_ = 0;
  double thetad_max_ = 0;
};

}  // namespace lightcap::sim
