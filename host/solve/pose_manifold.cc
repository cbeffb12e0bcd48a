// RightQuaternionManifold: exponential map on the right of a unit quaternion, and its Jacobians.
#include "host/solve/pose_manifold.h"

#include <Eigen/Geometry>

#include <cmath>

#include "common/geometry/rotation.h"

namespace lightcap::solve {
namespace {

Eigen::Quaterniond FromArray(const double* q) { return Eigen::Quaterniond(q[0], q[1], q[2], q[3]); }

void ToArray(const Eigen::Quaterniond& q, double* out) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

}  // namespace

bool RightQuaternionManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const Eigen::Quaterniond dq = AngleAxisToQuaternion(Eigen::Vector3d(delta[0], delta[1], delta[2]));
  ToArray((FromArray(x) * dq).normalized(), x_plus_delta);
  return true;
}

bool RightQuaternionManifold::PlusJacobian(const double* x, double* jacobian) const {
  const double w = x[0], a = x[1], b = x[2], c = x[3];
  const double J[12] = {-a, -b, -c,  //
                        w,  -c, b,   //
                        c,  w,  -a,  //
                        -b, a,  w};
  for (int i = 0; i < 12; ++i) jacobian[i] = 0.5 * J[i];
  return true;
}

bool RightQuaternionManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Vector3d w = QuaternionToAngleAxis(FromArray(x).conjugate() * FromArray(y));
  y_minus_x[0] = w.x();
  y_minus_x[1] = w.y();
  y_minus_x[2] = w.z();
  return true;
}

bool RightQuaternionManifold::MinusJacobian(const double* x, double* jacobian) const {
  double plus[12];
  PlusJacobian(x, plus);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) jacobian[r * 4 + c] = 4.0 * plus[c * 3 + r];
  }
  return true;
}

}  // namespace lightcap::solve
