// Whitened reprojection error of one pattern point, templated on the camera model (STYLE: cost functors).
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>

#include "common/geometry/rotation.h"

namespace lightcap::solve {

// Residual of pattern point p_pattern (pattern frame, metres) observed at pixel observed_px with standard deviation
// sigma_px per coordinate:
//   p_world = T_world_pattern · p_pattern,  p_cam = T_world_cam⁻¹ · p_world,
//   r = (CameraModel::Project(intrinsics, p_cam) − observed_px) / sigma_px      (2 residuals, σ units)
// Parameter blocks: intrinsics (CameraModel::kNumParams, the model's order), T_world_cam and T_world_pattern as
// pose blocks of 7 doubles (qw qx qy qz tx ty tz, see pose_manifold.h).
//
// A point outside the model's domain (behind the camera, past the distortion fold) makes operator() return false:
// Ceres then rejects the step that led there, and a caller that evaluates at a fixed estimate counts the
// observation as a projection failure. Nothing is ever silently zeroed.
//
//   problem.AddResidualBlock(ReprojectionCost<PinholeBrownConrady>::Create(uv, 0.2, p), loss, K, cam, pattern);
template <typename CameraModel>
class ReprojectionCost {
 public:
  ReprojectionCost(const Eigen::Vector2d& observed_px, double sigma_px, const Eigen::Vector3d& p_pattern)
      : observed_px_(observed_px), inv_sigma_(1.0 / sigma_px), p_pattern_(p_pattern) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* T_world_cam, const T* T_world_pattern, T* residuals) const {
    const T p[3] = {T(p_pattern_.x()), T(p_pattern_.y()), T(p_pattern_.z())};
    T p_world[3];
    lightcap::QuaternionRotatePoint(T_world_pattern, p, p_world);
    const T d[3] = {p_world[0] + T_world_pattern[4] - T_world_cam[4], p_world[1] + T_world_pattern[5] - T_world_cam[5],
                    p_world[2] + T_world_pattern[6] - T_world_cam[6]};
    const T q_cam_world[4] = {T_world_cam[0], -T_world_cam[1], -T_world_cam[2], -T_world_cam[3]};
    T p_cam[3];
    lightcap::QuaternionRotatePoint(q_cam_world, d, p_cam);
    T uv[2];
    if (!CameraModel::Project(intrinsics, p_cam, uv)) return false;
    residuals[0] = (uv[0] - T(observed_px_.x())) * T(inv_sigma_);
    residuals[1] = (uv[1] - T(observed_px_.y())) * T(inv_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& observed_px, double sigma_px,
                                     const Eigen::Vector3d& p_pattern) {
    return new ceres::AutoDiffCostFunction<ReprojectionCost, 2, CameraModel::kNumParams, 7, 7>(
        new ReprojectionCost(observed_px, sigma_px, p_pattern));
  }

 private:
  Eigen::Vector2d observed_px_;
  double inv_sigma_;
  Eigen::Vector3d p_pattern_;
};

}  // namespace lightcap::solve
