// Rigid3d: composition, inverse, matrix conversions and pose error helpers (see rigid3.h).
#include "common/geometry/rigid3.h"

#include <Eigen/SVD>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <ostream>
#include <sstream>

#include "common/geometry/rotation.h"

namespace lightcap {

Rigid3d::Rigid3d(const Eigen::Quaterniond& rotation_in, const Eigen::Vector3d& translation_in)
    : rotation(rotation_in.normalized()), translation(translation_in) {}

Rigid3d Rigid3d::FromAngleAxisTranslation(const Eigen::Vector3d& aa, const Eigen::Vector3d& t) {
  return Rigid3d(AngleAxisToQuaternion(aa), t);
}

bool Rigid3d::FromMatrix4(const Eigen::Matrix4d& M, Rigid3d* T, std::string* why, double tolerance) {
  auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (!M.allFinite()) return fail("the 4x4 pose matrix has a non-finite entry");
  if (!((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <= tolerance)) {
    std::ostringstream os;
    os << "the last row of the 4x4 pose matrix must be [0 0 0 1], got [" << M.row(3) << "]";
    return fail(os.str());
  }
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double orthonormality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!(orthonormality <= tolerance)) {
    std::ostringstream os;
    os << "the rotation block of the 4x4 pose matrix is not orthonormal: |R^T R - I| = " << orthonormality << " > "
       << tolerance;
    return fail(os.str());
  }
  if (!(R.determinant() > 0)) return fail("the rotation block of the 4x4 pose matrix is a reflection (det < 0)");
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d R_projected = svd.matrixU() * svd.matrixV().transpose();
  *T = Rigid3d(Eigen::Quaterniond(R_projected), M.topRightCorner<3, 1>());
  return true;
}

Eigen::Matrix4d Rigid3d::ToMatrix4() const {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = rotation.toRotationMatrix();
  M.topRightCorner<3, 1>() = translation;
  return M;
}

Eigen::Vector3d Rigid3d::ToAngleAxis() const { return QuaternionToAngleAxis(rotation); }

Rigid3d Rigid3d::Inverse() const {
  Rigid3d inverse;
  inverse.rotation = rotation.conjugate();
  inverse.translation = -(inverse.rotation * translation);
  return inverse;
}

Rigid3d operator*(const Rigid3d& T_a_b, const Rigid3d& T_b_c) {
  Rigid3d T_a_c;
  T_a_c.rotation = (T_a_b.rotation * T_b_c.rotation).normalized();
  T_a_c.translation = T_a_b.rotation * T_b_c.translation + T_a_b.translation;
  return T_a_c;
}

Eigen::Vector3d operator*(const Rigid3d& T_a_b, const Eigen::Vector3d& p_b) {
  return T_a_b.rotation * p_b + T_a_b.translation;
}

double RotationErrorDeg(const Rigid3d& T1, const Rigid3d& T2) {
  return RotationAngle(T1.rotation, T2.rotation) * (180.0 / std::numbers::pi);
}

double TranslationError(const Rigid3d& T1, const Rigid3d& T2) { return (T1.translation - T2.translation).norm(); }

std::ostream& operator<<(std::ostream& os, const Rigid3d& T) {
  const std::streamsize precision = os.precision(std::numeric_limits<double>::max_digits10);
  os << "Rigid3d(q_wxyz=[" << T.rotation.w() << ", " << T.rotation.x() << ", " << T.rotation.y() << ", "
     << T.rotation.z() << "], t=[" << T.translation.x() << ", " << T.translation.y() << ", " << T.translation.z()
     << "])";
  os.precision(precision);
  return os;
}

}  // namespace lightcap
