// T_world_cam = T_world_rig · T_rig_cam and its covariance; hand_eye.yaml and the T_rig_cam source rules.
#include <gtest/gtest.h>

#include <fstream>

#include "common/geometry/rotation.h"
#include "host/register/probe_registration.h"
#include "tests/testing/test_support.h"

namespace lightcap::reg {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

Rigid3d Plus(const Rigid3d& T, const Vec6& d) {  // R·Exp(ω), t + υ
  return Rigid3d(T.rotation * AngleAxisToQuaternion(d.head<3>()), T.translation + d.tail<3>());
}
Vec6 Minus(const Rigid3d& A, const Rigid3d& B) {
  Vec6 d;
  d.head<3>() = QuaternionToAngleAxis(B.rotation.conjugate() * A.rotation);
  d.tail<3>() = A.translation - B.translation;
  return d;
}

// The composed covariance equals J_r Σ_r J_rᵀ + J_c Σ_c J_cᵀ with the Jacobians taken by central differences of the
// composition itself (T_rig_cam perturbed as R·Exp(ω), t + υ with υ in the rig frame). Central
// differences with h = 1e-6 are exact to O(h²) ≈ 1e-12 relative; 1e-7 leaves room for rounding (ε/h ≈ 1e-10).
TEST(ComposeProbePose, CovarianceMatchesNumericJacobians) {
  std::mt19937_64 rng = lightcap::testing::TestRng();
  std::normal_distribution<double> n(0, 1);
  const Rigid3d T_wr = Rigid3d::FromAngleAxisTranslation({0.3, -0.2, 1.1}, {1.0, -2.0, 1.4});
  const Rigid3d T_rc = Rigid3d::FromAngleAxisTranslation({0.05, 0.1, -0.3}, {0.02, -0.01, 0.15});
  Eigen::Matrix<double, 6, 6> A, B;
  for (int i = 0; i < 36; ++i) A(i / 6, i % 6) = n(rng), B(i / 6, i % 6) = n(rng);
  const Mat6 S_r = 1e-6 * A * A.transpose(), S_c = 1e-6 * B * B.transpose();
  Rigid3d T_wc;
  Mat6 C;
  ComposeProbePose(T_wr, S_r, T_rc, S_c, &T_wc, &C);
  EXPECT_LT(TranslationError(T_wc, T_wr * T_rc), 1e-15);
  Mat6 Jr, Jc;
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Vec6 d = Vec6::Zero();
    d(k) = h;
    Jr.col(k) = (Minus(Plus(T_wr, d) * T_rc, T_wc) - Minus(Plus(T_wr, -d) * T_rc, T_wc)) / (2 * h);
    Jc.col(k) = (Minus(T_wr * Plus(T_rc, d), T_wc) - Minus(T_wr * Plus(T_rc, -d), T_wc)) / (2 * h);
  }
  const Mat6 expected = Jr * S_r * Jr.transpose() + Jc * S_c * Jc.transpose();
  EXPECT_LT((C - expected).norm(), 1e-7 * expected.norm()) << C << "\n\n" << expected;
}

TEST(RigCamSource, HandEyeFileThenStudioThenAOneLineError) {
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  std::filesystem::create_directories(dir / "out");
  const session::SessionPaths paths(dir);
  Studio studio;
  studio.rig = Rig{};
  EXPECT_EQ(lightcap::testing::ErrorOf([&] { ResolveRigCam(paths, studio, std::nullopt); }),
            "rig.T_rig_cam is not calibrated: run lightcap handeye " + dir.string() + " first");
  studio.rig->T_rig_cam = Rigid3d::FromAngleAxisTranslation({0, 0, 0.1}, {0, 0, 0.15});
  studio.rig->T_rig_cam_sigma = PoseSigma{0.001, 0.0005};
  RigCamPrior p = ResolveRigCam(paths, studio, std::nullopt);
  EXPECT_EQ(p.source, "studio");
  EXPECT_DOUBLE_EQ(p.covariance(0, 0), 1e-6);
  EXPECT_DOUBLE_EQ(p.covariance(5, 5), 0.25e-6);
  {
    std::ofstream f(dir / "out" / "hand_eye.yaml");
    f << "format: lightcap.hand_eye/1\n"
         "T_rig_cam: {rotation_wxyz: [1, 0, 0, 0], translation_m: [0.01, 0.02, 0.16]}\n"
         "pose_sigma: [0.001, 0.001, 0.002, 0.0003, 0.0003, 0.0004]\n"
         "stations: []\n";
  }
  p = ResolveRigCam(paths, studio, std::nullopt);
  EXPECT_EQ(p.source, "hand_eye");
  EXPECT_DOUBLE_EQ(p.T_rig_cam.translation.z(), 0.16);
  EXPECT_DOUBLE_EQ(p.covariance(2, 2), 4e-6);
  {
    std::ofstream f(dir / "bad.yaml");
    f << "format: lightcap.hand_eye/1\nT_rig_cam: {rotation_wxyz: [1, 0, 0, 0], translation_m: [0, 0, 0]}\n"
         "pose_sigma: [0.001, 0.001]\n";
  }
  const std::string error = lightcap::testing::ErrorOf([&] { ResolveRigCam(paths, studio, dir / "bad.yaml"); });
  EXPECT_NE(error.find("bad.yaml:3: pose_sigma:"), std::string::npos) << error;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace lightcap::reg
