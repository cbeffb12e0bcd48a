// Tests of Rigid3d (composition, inverse, matrix conversions, error helpers) and of the Rigid3dNear matcher.
#include "common/geometry/rigid3.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "common/geometry/rotation.h"
#include "tests/common/geometry/rigid3_matchers.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using testing::Rigid3dNear;

constexpr double kEps = std::numeric_limits<double>::epsilon();

Rigid3d RandomPose(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return Rigid3d(q, Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * 5.0);
}

Eigen::Vector3d RandomPoint(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 5.0);
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
}

// Poses of a few metres and points of a few metres: each operation rounds to ~ε·10 m; compositions of three
// take 1e-13 m / 1e-14 rad with room to spare (ε·10 m ≈ 2e-15 m).
constexpr double kRotTol = 1e-14;
constexpr double kTransTol = 1e-13;

TEST(Rigid3dTest, DefaultIsIdentityAndConstructorNormalises) {
  const Rigid3d identity;
  EXPECT_EQ(identity.rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_EQ(identity.translation, Eigen::Vector3d::Zero());
  const Rigid3d T(Eigen::Quaterniond(2, 0, 0, 0), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(T.rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_EQ(T * Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(2, 3, 4));
}

TEST(Rigid3dTest, FramesComposeAsNamed) {
  // T_world_cam: camera 2 m up at (1, 0, 2), rotated 90° about world z. A point 1 m in front of the camera.
  const Rigid3d T_world_cam =
      Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0, 0, std::numbers::pi / 2), Eigen::Vector3d(1, 0, 2));
  const Eigen::Vector3d p_world = T_world_cam * Eigen::Vector3d(1, 0, 0);
  EXPECT_LE((p_world - Eigen::Vector3d(1, 1, 2)).norm(), 4 * kEps);
  EXPECT_LE((T_world_cam.Inverse() * p_world - Eigen::Vector3d(1, 0, 0)).norm(), 8 * kEps);
}

TEST(Rigid3dTest, CompositionInverseAndPointsAgree) {
  std::mt19937_64 rng = testing::TestRng();
  for (int i = 0; i < 1000; ++i) {
    const Rigid3d T_a_b = RandomPose(rng), T_b_c = RandomPose(rng), T_c_d = RandomPose(rng);
    const Eigen::Vector3d p_c = RandomPoint(rng);
    const Rigid3d T_a_c = T_a_b * T_b_c;
    ASSERT_NEAR(T_a_c.rotation.norm(), 1.0, 2 * kEps);
    ASSERT_LE((T_a_c * p_c - T_a_b * (T_b_c * p_c)).norm(), kTransTol);
    ASSERT_THAT((T_a_b * T_b_c) * T_c_d, Rigid3dNear(T_a_b * (T_b_c * T_c_d), kRotTol, kTransTol));
    ASSERT_THAT(T_a_b * T_a_b.Inverse(), Rigid3dNear(Rigid3d::Identity(), kRotTol, kTransTol));
    ASSERT_THAT(T_a_b.Inverse() * T_a_b, Rigid3dNear(Rigid3d::Identity(), kRotTol, kTransTol));
    ASSERT_THAT(T_a_c.Inverse(), Rigid3dNear(T_b_c.Inverse() * T_a_b.Inverse(), kRotTol, kTransTol));
  }
}

TEST(Rigid3dTest, Matrix4RoundTripAndMatchesHomogeneousProduct) {
  std::mt19937_64 rng = testing::TestRng();
  for (int i = 0; i < 1000; ++i) {
    const Rigid3d T = RandomPose(rng);
    const Eigen::Matrix4d M = T.ToMatrix4();
    const Eigen::Vector3d p = RandomPoint(rng);
    ASSERT_LE(((M * p.homogeneous()).head<3>() - T * p).norm(), kTransTol);
    Rigid3d back;
    std::string why;
    ASSERT_TRUE(Rigid3d::FromMatrix4(M, &back, &why)) << why;
    ASSERT_THAT(back, Rigid3dNear(T, kRotTol, 0.0));
    ASSERT_NEAR(back.rotation.norm(), 1.0, 2 * kEps);
  }
}

TEST(Rigid3dTest, FromMatrix4RejectsWhatIsNotARigidTransform) {
  Rigid3d T = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1, 2, 3));
  const Rigid3d untouched = T;
  std::string why;
  Eigen::Matrix4d scaled = T.ToMatrix4();
  scaled.topLeftCorner<3, 3>() *= 1.01;
  EXPECT_FALSE(Rigid3d::FromMatrix4(scaled, &T, &why));
  EXPECT_NE(why.find("not orthonormal"), std::string::npos) << why;
  Eigen::Matrix4d reflection = Eigen::Matrix4d::Identity();
  reflection(0, 0) = -1;
  EXPECT_FALSE(Rigid3d::FromMatrix4(reflection, &T, &why));
  EXPECT_NE(why.find("reflection"), std::string::npos) << why;
  Eigen::Matrix4d projective = Eigen::Matrix4d::Identity();
  projective(3, 0) = 0.5;
  EXPECT_FALSE(Rigid3d::FromMatrix4(projective, &T, &why));
  EXPECT_NE(why.find("last row"), std::string::npos) << why;
  Eigen::Matrix4d nan = Eigen::Matrix4d::Identity();
  nan(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(Rigid3d::FromMatrix4(nan, &T, &why));
  EXPECT_THAT(T, Rigid3dNear(untouched, 0.0, 0.0));
  // Within tolerance: accepted and projected onto SO(3).
  Eigen::Matrix4d nearly = untouched.ToMatrix4();
  nearly(0, 1) += 1e-9;
  ASSERT_TRUE(Rigid3d::FromMatrix4(nearly, &T, &why)) << why;
  EXPECT_NEAR(T.rotation.norm(), 1.0, 2 * kEps);
  EXPECT_THAT(T, Rigid3dNear(untouched, 1e-8, 0.0));
}

TEST(Rigid3dTest, AngleAxisRoundTripAndErrorHelpers) {
  const Eigen::Vector3d aa(0.3, -0.2, 0.1);
  const Rigid3d T = Rigid3d::FromAngleAxisTranslation(aa, Eigen::Vector3d(1, 2, 3));
  EXPECT_LE((T.ToAngleAxis() - aa).norm(), 4 * kEps);
  const Rigid3d moved = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0, 0, 0.01), Eigen::Vector3d::Zero()) *
                        Rigid3d(T.rotation, T.translation + Eigen::Vector3d(0, 0.3, 0.4));
  EXPECT_NEAR(RotationErrorDeg(T, moved), 0.01 * 180 / std::numbers::pi, 1e-12);
  const Rigid3d shifted(T.rotation, T.translation + Eigen::Vector3d(0, 0.3, 0.4));
  EXPECT_NEAR(TranslationError(T, shifted), 0.5, 4 * kEps);
  EXPECT_EQ(RotationErrorDeg(T, shifted), 0.0);
}

TEST(Rigid3dMatcherTest, NaNNeverMatchesAndMismatchesExplain) {
  const Rigid3d T = Rigid3d::FromAngleAxisTranslation(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(1, 0, 0));
  Rigid3d nan_t = T;
  nan_t.translation.x() = std::numeric_limits<double>::quiet_NaN();
  Rigid3d nan_q = T;
  nan_q.rotation.w() = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  EXPECT_THAT(T, Rigid3dNear(T, 0.0, 0.0));
  EXPECT_THAT(nan_t, ::testing::Not(Rigid3dNear(T, kInf, kInf)));
  EXPECT_THAT(nan_q, ::testing::Not(Rigid3dNear(T, kInf, kInf)));
  EXPECT_THAT(T, ::testing::Not(Rigid3dNear(nan_t, kInf, kInf)));
  const Rigid3d off(T.rotation, T.translation + Eigen::Vector3d(0, 0, 1e-3));
  EXPECT_THAT(off, Rigid3dNear(T, 0.0, 1.1e-3));
  EXPECT_THAT(off, ::testing::Not(Rigid3dNear(T, 0.0, 0.9e-3)));
  const std::string explanation = ::testing::DescribeMatcher<const Rigid3d&>(Rigid3dNear(T, 1e-3, 2e-3));
  EXPECT_NE(explanation.find("0.001 rad"), std::string::npos) << explanation;
  std::ostringstream printed;
  printed << T;
  EXPECT_NE(printed.str().find("Rigid3d(q_wxyz=["), std::string::npos) << printed.str();
}

}  // namespace
}  // namespace lightcap
