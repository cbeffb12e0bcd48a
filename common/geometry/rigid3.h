// Rigid3d: a 3D rigid transform (rotation + translation), the pose type of lightcap (T_a_b, DESIGN §3).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <iosfwd>
#include <string>

namespace lightcap {

// A rigid transform T_a_b that maps points from frame b to frame a:  p_a = T_a_b * p_b = R·p_b + t.
// Composition follows the frame names:  T_a_c = T_a_b * T_b_c;  inverse: T_b_a = T_a_b.Inverse().
// translation is then the origin of frame b written in frame a (metres).
//
// Invariant: `rotation` is a unit quaternion. The constructor and every operation here return unit
// quaternions (normalised after composition, so rounding does not accumulate); code that assigns `rotation`
// directly must assign a unit quaternion.
//
//   Rigid3d T_world_cam = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0, 0, M_PI / 2), {1, 2, 3});
//   Eigen::Vector3d p_world = T_world_cam * p_cam;
struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // metres

  Rigid3d() = default;
  // rotation is normalised (it must be non-zero).
  Rigid3d(const Eigen::Quaterniond& rotation_in, const Eigen::Vector3d& translation_in);

  static Rigid3d Identity() { return Rigid3d(); }
  // aa: angle-axis (radians, θ·n); t: translation in metres.
  static Rigid3d FromAngleAxisTranslation(const Eigen::Vector3d& aa, const Eigen::Vector3d& t);

  // From a homogeneous 4×4 [R t; 0 0 0 1]. Returns false and leaves *T untouched when an entry is not finite,
  // the last row differs from (0, 0, 0, 1) by more than tolerance, or R is not a rotation: ‖RᵀR − I‖_F > tolerance or
  // det R < 0; *why (if not null) then says which. A false return (not an exception) lets the edge use it; callers that
  // read a file wrap it into an InputError naming the file and field. R within tolerance is projected onto SO(3)
  // (nearest rotation, SVD), so the stored quaternion is exactly unit.
  [[nodiscard]] static bool FromMatrix4(const Eigen::Matrix4d& M, Rigid3d* T, std::string* why = nullptr,
                                        double tolerance = 1e-6);

  // [R t; 0 0 0 1].
  Eigen::Matrix4d ToMatrix4() const;
  // The rotation as angle-axis θ·n, θ in [0, π] (radians).
  Eigen::Vector3d ToAngleAxis() const;
  // T_b_a from T_a_b.
  Rigid3d Inverse() const;
};

// T_a_c = T_a_b * T_b_c.
Rigid3d operator*(const Rigid3d& T_a_b, const Rigid3d& T_b_c);
// p_a = T_a_b * p_b.
Eigen::Vector3d operator*(const Rigid3d& T_a_b, const Eigen::Vector3d& p_b);

// Angle of the relative rotation R_1ᵀ·R_2 in degrees, for reports and test messages (inside, use
// RotationAngle of rotation.h, radians).
double RotationErrorDeg(const Rigid3d& T1, const Rigid3d& T2);
// |t_1 − t_2| in metres: distance between the two poses' translations (both must map into the same frame a).
double TranslationError(const Rigid3d& T1, const Rigid3d& T2);

// "Rigid3d(q_wxyz=[w, x, y, z], t=[x, y, z])", full precision.
std::ostream& operator<<(std::ostream& os, const Rigid3d& T);

}  // namespace lightcap
