// The one place where calib's Rigid3d poses meet the pose type of studio.h / calibration_file.h.
//
// Those files hold poses as Eigen::Isometry3d today and are planned to move to Rigid3d: both overloads exist, so the
// call sites (AssignPose(T, &camera.T_world_cam), ToRigid3d(camera.T_world_cam)) compile unchanged either way.
#pragma once

#include <Eigen/Geometry>

#include "common/geometry/rigid3.h"

namespace lightcap::solve {

// *to = from, as an isometry [R t; 0 0 0 1] with R from the unit quaternion.
void AssignPose(const Rigid3d& from, Eigen::Isometry3d* to);
inline void AssignPose(const Rigid3d& from, Rigid3d* to) { *to = from; }

// The rigid transform of an isometry whose linear part is a rotation (studio.h's pose invariant); the rotation is
// projected onto SO(3) by Rigid3d::FromMatrix4 (nearest rotation) to keep the quaternion exactly unit.
Rigid3d ToRigid3d(const Eigen::Isometry3d& T);
inline Rigid3d ToRigid3d(const Rigid3d& T) { return T; }

}  // namespace lightcap::solve
