// Ceres manifolds for lightcap's pose blocks: unit quaternion with a right (body-frame) perturbation, and SE(3).
#pragma once

#include <ceres/manifold.h>
#include <ceres/product_manifold.h>

#include <array>

#include "common/geometry/rigid3.h"

namespace lightcap::solve {

// Unit quaternion q = (w, x, y, z) (Ceres' and rotation.h's array order) perturbed on the right:
//   Plus(q, ω) = q ⊗ Exp(ω),  Exp(ω) = (cos(|ω|/2), sin(|ω|/2)·ω/|ω|),
// i.e. R(q ⊞ ω) = R(q)·Exp([ω]×): ω is a rotation vector in radians in the frame the quaternion maps *from*
// (for q_world_cam: the camera frame). This is the convention of pose_sigma in calibration.yaml, so covariances in
// this tangent space are the file's directly. (Ceres' QuaternionManifold perturbs on the left, by an angle 2|δ|.)
class RightQuaternionManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  // 4×3 row-major ∂(x ⊞ δ)/∂δ at δ = 0 = ½·[−v; w·I + [v]×], q = (w, v).
  bool PlusJacobian(const double* x, double* jacobian) const override;
  // Log(x⁻¹ ⊗ y), the rotation vector (radians) with |·| ≤ π.
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  // 3×4 row-major, the pseudo-inverse of PlusJacobian: 4·PlusJacobianᵀ (its columns are orthogonal, norm ½).
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// A pose block of 7 doubles (qw qx qy qz tx ty tz) for T_a_b: rotation perturbed by RightQuaternionManifold (ω in
// frame b), translation additive (υ in frame a, metres). Tangent order (ωx ωy ωz υx υy υz).
using PoseManifold = ceres::ProductManifold<RightQuaternionManifold, ceres::EuclideanManifold<3>>;

// The 7 doubles of a PoseManifold block, and back (the quaternion renormalised: Ceres' updates keep it unit only to
// rounding).
using PoseBlock = std::array<double, 7>;
inline PoseBlock ToPoseBlock(const Rigid3d& T) {
  return {T.rotation.w(),    T.rotation.x(),    T.rotation.y(),   T.rotation.z(),
          T.translation.x(), T.translation.y(), T.translation.z()};
}
inline Rigid3d FromPoseBlock(const PoseBlock& b) {
  return Rigid3d(Eigen::Quaterniond(b[0], b[1], b[2], b[3]).normalized(), Eigen::Vector3d(b[4], b[5], b[6]));
}

}  // namespace lightcap::solve
