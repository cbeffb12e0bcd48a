// Isometry3d ↔ Rigid3d for the studio and calibration-file pose fields.
#include "host/solve/pose_conversion.h"

namespace lightcap::solve {

void AssignPose(const Rigid3d& from, Eigen::Isometry3d* to) {
  to->setIdentity();
  to->linear() = from.rotation.toRotationMatrix();
  to->translation() = from.translation;
}

Rigid3d ToRigid3d(const Eigen::Isometry3d& T) {
  Rigid3d out;
  // Tolerance far above rounding, far below a non-rotation: the studio.h invariant holds to 1e-9.
  if (!Rigid3d::FromMatrix4(T.matrix(), &out, nullptr, 1e-6)) {
    out = Rigid3d(Eigen::Quaterniond(T.linear()).normalized(), T.translation());
  }
  return out;
}

}  // namespace lightcap::solve
