// Marker reprojection costs of registration (host/register/rig_registration.cc): the triangulation cost of a world
// point and the rig-pose cost, both solve::ReprojectionCost with the witness held fixed, dispatched on the witness's
// camera model; and their linearisations for covariances and the motion test.
#pragma once

#include <Eigen/Core>

#include "host/register/rig_registration.h"
#include "host/solve/pose_manifold.h"

namespace ceres {
class CostFunction;
}

namespace lightcap::reg {

// Whitened residual (2) and its Jacobians in the tangent spaces: rig pose (2×6), camera pose (2×6), intrinsics (2×N).
struct Linearised {
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, 6> J_rig;
  Eigen::Matrix<double, 2, 6> J_cam;
  Eigen::MatrixXd J_K;
};

// Residual of observation o of rig point p_rig and its Jacobians (rig pose, camera pose, intrinsics); false when not
// projectable or not finite.
bool Linearise(const MarkerObservation& o, const Eigen::Vector3d& p_rig, const WitnessCamera& cam,
               const solve::PoseBlock& cam_block, const solve::PoseBlock& rig_block, Linearised* out);

// The rig-pose residual only, witnesses fixed (the hot path: Jets, no cost-function allocation).
bool LineariseRig(const MarkerObservation& o, const Eigen::Vector3d& p_rig, const WitnessCamera& cam,
                  const solve::PoseBlock& cam_block, const solve::PoseBlock& rig_block, Eigen::Vector2d* r,
                  Eigen::Matrix<double, 2, 6>* J);

// The triangulation residual of a world point X seen by a fixed witness and its 2×3 Jacobian (Jets, no allocation);
// false when not projectable or not finite.
bool LinearisePoint(const MarkerObservation& o, const WitnessCamera& cam, const solve::PoseBlock& cam_block,
                    const Eigen::Vector3d& X, Eigen::Vector2d* r, Eigen::Matrix<double, 2, 3>* J);

// The Ceres cost (owned by the problem it is added to) on the rig pose block (7).
ceres::CostFunction* PoseCost(const MarkerObservation& o, const Eigen::Vector3d& p_rig, const WitnessCamera& cam,
                              const solve::PoseBlock& cam_block);

}  // namespace lightcap::reg
