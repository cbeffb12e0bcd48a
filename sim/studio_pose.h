// The one conversion between the pose type of Studio (StudioCamera::T_world_cam, Rig::T_rig_cam) and Rigid3d.
//
// sim/ works in Rigid3d throughout and converts only here, at the Studio boundary. StudioPose follows whatever
// type Studio declares, and both helpers become the identity when that type is Rigid3d, so a switch of Studio to
// Rigid3d needs no change here.
#pragma once

#include <Eigen/Geometry>
#include <type_traits>
#include <utility>

#include "common/geometry/rigid3.h"
#include "common/studio/studio.h"

namespace lightcap::sim {

using StudioPose = std::remove_cvref_t<decltype(*std::declval<StudioCamera>().T_world_cam)>;
static_assert(std::is_same_v<StudioPose, std::remove_cvref_t<decltype(*std::declval<Rig>().T_rig_cam)>>,
              "StudioCamera::T_world_cam and Rig::T_rig_cam must have the same pose type");

// Studio pose → Rigid3d (a rotation matrix satisfying studio.h's invariant becomes a unit quaternion).
template <typename Pose = StudioPose>
Rigid3d ToRigid3d(const Pose& T) {
  if constexpr (std::is_same_v<Pose, Rigid3d>) {
    return T;
  } else {
    return Rigid3d(Eigen::Quaterniond(T.linear()), T.translation());
  }
}

// Rigid3d → Studio pose.
template <typename Pose = StudioPose>
Pose ToStudioPose(const Rigid3d& T) {
  if constexpr (std::is_same_v<Pose, Rigid3d>) {
    return T;
  } else {
    Pose out = Pose::Identity();
    out.linear() = T.rotation.toRotationMatrix();
    out.translation() = T.translation;
    return out;
  }
}

}  // namespace lightcap::sim
