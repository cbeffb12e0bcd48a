// Marker reprojection costs of registration: see rig_costs.h.
#include "host/register/rig_costs.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <memory>
#include <variant>

#include "host/solve/reprojection_cost.h"

namespace lightcap::reg {
namespace {

// 7×6 ∂(x ⊞ δ)/∂δ of a pose block (solve::PoseManifold).
Eigen::Matrix<double, 7, 6> PosePlusJacobian(const solve::PoseBlock& x) {
  static const solve::PoseManifold manifold;
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> J;
  manifold.PlusJacobian(x.data(), J.data());
  return J;
}

// Whitened reprojection error of a world point seen by a fixed camera: the triangulation cost.
template <typename CameraModel>
class PointReprojectionCost {
 public:
  PointReprojectionCost(const Eigen::Vector2d& uv, double sigma_px, const double* intrinsics,
                        const solve::PoseBlock& T_world_cam)
      : uv_(uv), inv_sigma_(1.0 / sigma_px), T_world_cam_(T_world_cam) {
    std::copy(intrinsics, intrinsics + CameraModel::kNumParams, intrinsics_.begin());
  }
  template <typename T>
  bool operator()(const T* p_world, T* residuals) const {
    const T d[3] = {p_world[0] - T(T_world_cam_[4]), p_world[1] - T(T_world_cam_[5]), p_world[2] - T(T_world_cam_[6])};
    const T q_cam_world[4] = {T(T_world_cam_[0]), T(-T_world_cam_[1]), T(-T_world_cam_[2]), T(-T_world_cam_[3])};
    T p_cam[3];
    lightcap::QuaternionRotatePoint(q_cam_world, d, p_cam);
    T K[CameraModel::kNumParams];
    for (int i = 0; i < CameraModel::kNumParams; ++i) K[i] = T(intrinsics_[i]);
    T uv[2];
    if (!CameraModel::Project(K, p_cam, uv)) return false;
    residuals[0] = (uv[0] - T(uv_.x())) * T(inv_sigma_);
    residuals[1] = (uv[1] - T(uv_.y())) * T(inv_sigma_);
    return true;
  }

 private:
  Eigen::Vector2d uv_;
  double inv_sigma_;
  solve::PoseBlock T_world_cam_;
  std::array<double, CameraModel::kNumParams> intrinsics_{};
};

// The rig-pose residual of solve::ReprojectionCost with the witness's intrinsics and pose held in the functor, so that
// the Jets carry the rig pose's 7 parameters only (the witnesses are fixed while solving; their Jacobians are taken
// once, for the covariance, with the full ReprojectionCost).
template <typename CameraModel>
class RigPoseCost {
 public:
  RigPoseCost(const Eigen::Vector2d& uv, double sigma_px, const Eigen::Vector3d& p_rig, const double* intrinsics,
              const solve::PoseBlock& T_world_cam)
      : cost_(uv, sigma_px, p_rig), T_world_cam_(T_world_cam) {
    std::copy(intrinsics, intrinsics + CameraModel::kNumParams, intrinsics_.begin());
  }
  template <typename T>
  bool operator()(const T* T_world_rig, T* residuals) const {
    T K[CameraModel::kNumParams], cam[7];
    for (int i = 0; i < CameraModel::kNumParams; ++i) K[i] = T(intrinsics_[i]);
    for (int i = 0; i < 7; ++i) cam[i] = T(T_world_cam_[i]);
    return cost_(K, cam, T_world_rig, residuals);
  }
  static ceres::CostFunction* Create(const Eigen::Vector2d& uv, double sigma_px, const Eigen::Vector3d& p_rig,
                                     const double* intrinsics, const solve::PoseBlock& T_world_cam) {
    return new ceres::AutoDiffCostFunction<RigPoseCost, 2, 7>(
        new RigPoseCost(uv, sigma_px, p_rig, intrinsics, T_world_cam));
  }

 private:
  solve::ReprojectionCost<CameraModel> cost_;
  solve::PoseBlock T_world_cam_;
  std::array<double, CameraModel::kNumParams> intrinsics_{};
};

template <typename Model>
bool LineariseT(const MarkerObservation& o, const Eigen::Vector3d& p_rig, const WitnessCamera& cam,
                const solve::PoseBlock& cam_block, const solve::PoseBlock& rig_block, Linearised* out) {
  std::unique_ptr<ceres::CostFunction> cost(solve::ReprojectionCost<Model>::Create(o.uv_px, o.sigma_px, p_rig));
  const double* params[3] = {cam.intrinsics.params.data(), cam_block.data(), rig_block.data()};
  Eigen::Matrix<double, 2, Model::kNumParams, Eigen::RowMajor> JK;
  Eigen::Matrix<double, 2, 7, Eigen::RowMajor> Jc, Jr;
  double* jac[3] = {JK.data(), Jc.data(), Jr.data()};
  if (!cost->Evaluate(params, out->r.data(), jac)) return false;
  out->J_rig = Jr * PosePlusJacobian(rig_block);
  out->J_cam = Jc * PosePlusJacobian(cam_block);
  out->J_K = JK;
  return out->r.allFinite() && out->J_rig.allFinite() && out->J_cam.allFinite() && out->J_K.allFinite();
}

// Whitened residual and its 2×6 Jacobian in the rig pose's tangent space (witnesses fixed): the functor evaluated on
// Jets directly (no cost-function allocation on this hot path).
template <typename Model>
bool LineariseRigT(const MarkerObservation& o, const Eigen::Vector3d& p_rig, const WitnessCamera& cam,
                   const solve::PoseBlock& cam_block, const solve::PoseBlock& rig_block, Eigen::Vector2d* r,
                   Eigen::Matrix<double, 2, 6>* J) {
  using Jet = ceres::Jet<double, 7>;
  const RigPoseCost<Model> cost(o.uv_px, o.sigma_px, p_rig, cam.intrinsics.params.data(), cam_block);
  Jet x[7], res[2];
  for (int i = 0; i < 7; ++i) x[i] = Jet(rig_block[i], i);
  if (!cost(x, res)) return false;
  Eigen::Matrix<double, 2, 7> Jr;
  for (int k = 0; k < 2; ++k) {
    (*r)(k) = res[k].a;
    Jr.row(k) = res[k].v.transpose();
  }
  *J = Jr * PosePlusJacobian(rig_block);
  return r->allFinite() && J->allFinite();
}

template <typename Model>
bool LinearisePointT(const MarkerObservation& o, const WitnessCamera& cam, const solve::PoseBlock& cam_block,
                     const Eigen::Vector3d& X, Eigen::Vector2d* r, Eigen::Matrix<double, 2, 3>* J) {
  using Jet = ceres::Jet<double, 3>;
  const PointReprojectionCost<Model> cost(o.uv_px, o.sigma_px, cam.intrinsics.params.data(), cam_block);
  Jet x[3], res[2];
  for (int i = 0; i < 3; ++i) x[i] = Jet(X[i], i);
  if (!cost(x, res)) return false;
  for (int k = 0; k < 2; ++k) {
    (*r)(k) = res[k].a;
    J->row(k) = res[k].v.transpose();
  }
  return r->allFinite() && J->allFinite();
}

}  // namespace

bool LinearisePoint(const MarkerObservation& o, const WitnessCamera& cam, const solve::PoseBlock& cam_block,
                    const Eigen::Vector3d& X, Eigen::Vector2d* r, Eigen::Matrix<double, 2, 3>* J) {
  return std::visit(
      [&](const auto& m) { return LinearisePointT<std::decay_t<decltype(m)>>(o, cam, cam_block, X, r, J); },
      cam.intrinsics.model);
}

bool Linearise(const MarkerObservation& o, const Eigen::Vector3d& p_rig, const WitnessCamera& cam,
               const solve::PoseBlock& cam_block, const solve::PoseBlock& rig_block, Linearised* out) {
  return std::visit(
      [&](const auto& m) { return LineariseT<std::decay_t<decltype(m)>>(o, p_rig, cam, cam_block, rig_block, out); },
      cam.intrinsics.model);
}

ceres::CostFunction* PoseCost(const MarkerObservation& o, const Eigen::Vector3d& p_rig, const WitnessCamera& cam,
                              const solve::PoseBlock& cam_block) {
  return std::visit(
      [&](const auto& m) -> ceres::CostFunction* {
        return RigPoseCost<std::decay_t<decltype(m)>>::Create(o.uv_px, o.sigma_px, p_rig, cam.intrinsics.params.data(),
                                                              cam_block);
      },
      cam.intrinsics.model);
}

bool LineariseRig(const MarkerObservation& o, const Eigen::Vector3d& p_rig, const WitnessCamera& cam,
                  const solve::PoseBlock& cam_block, const solve::PoseBlock& rig_block, Eigen::Vector2d* r,
                  Eigen::Matrix<double, 2, 6>* J) {
  return std::visit(
      [&](const auto& m) {
        return LineariseRigT<std::decay_t<decltype(m)>>(o, p_rig, cam, cam_block, rig_block, r, J);
      },
      cam.intrinsics.model);
}

}  // namespace lightcap::reg
