// Calibration on synthetic scenes with known truth: exact recovery without noise, χ² of the whitened cost, σs
// consistent with the actual errors over seeds, outlier rejection, the world frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <tuple>

#include "common/geometry/rotation.h"
#include "host/calib/calibrator.h"
#include "host/calib/synthetic_scene.h"
#include "tests/testing/test_support.h"

namespace lightcap::calib {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// Standard normal quantiles for the two-sided bands used below.
double NormalQuantile(double p) {
  if (p == 0.0005) return -3.2905267314919;
  if (p == 0.9995) return 3.2905267314919;
  if (p == 0.001) return -3.0902323061678;
  if (p == 0.999) return 3.0902323061678;
  ADD_FAILURE() << "no normal quantile for p = " << p;
  return 0;
}

// Wilson–Hilferty: (χ²/k)^(1/3) is normal with mean 1 − 2/(9k) and variance 2/(9k); relative error of the quantile
// below 1 % for k ≥ 20 at these tails, far smaller than the band itself.
double ChiSquareQuantile(double dof, double p) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + NormalQuantile(p) * std::sqrt(a), 3);
}

// Pose error in the tangent convention of pose_sigma: R_true = R̂·Exp(ω) (ω camera frame), t_true = t̂ + υ.
Eigen::Matrix<double, 6, 1> PoseError(const Rigid3d& estimate, const Rigid3d& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = QuaternionToAngleAxis(estimate.rotation.conjugate() * truth.rotation);
  e.tail<3>() = truth.translation - estimate.translation;
  return e;
}

// Like sim/scenarios/default.yaml: 6 witnesses ~3.5 m from the set's centre at 2.5 m, 1080p at f ≈ 1150 px, an
// A0 asymmetric grid (11 × 4 circles, 0.1 m spacing) in 40 views plus the floor view.
SyntheticSceneOptions Studio(std::uint64_t seed, double sigma_px) {
  SyntheticSceneOptions o;
  o.num_cameras = 6;
  o.num_views = 40;
  o.pattern = CalibrationPattern{PatternKind::kAsymmetricCircles, 11, 4, 0.1, 0.07};
  o.focal_px = 1150;
  o.ring_radius_m = 3.5;
  o.noise_sigma_px = sigma_px;
  o.seed = seed;
  return o;
}

TEST(SyntheticCalibration, SceneIsUsable) {
  const SyntheticScene scene = MakeSyntheticScene(Studio(testing::TestSeed(), 0.2));
  EXPECT_EQ(FindDataProblem(scene.data), "");
  ASSERT_TRUE(scene.data.world_reference.has_value());
  std::vector<int> per_camera(scene.data.NumCameras(), 0);
  for (const PatternObservation& o : scene.data.observations) ++per_camera[o.camera];
  for (int c = 0; c < scene.data.NumCameras(); ++c) EXPECT_GE(per_camera[c], 5) << c;
}

// Tier 2: noise-free observations are recovered to the solver's tolerance (relative 1e-12 on cost and step): the
// bounds below are ~1e-9 relative, ~1000× what the solver reaches, far below any noise effect.
TEST(SyntheticCalibration, NoiseFreeSceneRecoveredExactly) {
  SyntheticSceneOptions o = Studio(testing::TestSeed(), 0.0);
  o.num_cameras = 4;
  o.num_views = 12;
  const SyntheticScene scene = MakeSyntheticScene(o);
  const CalibrationResult r = Calibrate(scene.data);
  EXPECT_LT(r.summary.rms_px, 1e-6);
  for (int c = 0; c < scene.data.NumCameras(); ++c) {
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR(r.estimate.intrinsics[c][i], scene.truth.intrinsics[c][i], 1e-6) << c << " " << i;
    for (int i = 4; i < 9; ++i)
      EXPECT_NEAR(r.estimate.intrinsics[c][i], scene.truth.intrinsics[c][i], 1e-8) << c << " " << i;
    const Eigen::Matrix<double, 6, 1> e = PoseError(r.estimate.T_world_cam[c], scene.truth.T_world_cam[c]);
    EXPECT_LT(e.head<3>().norm(), 1e-9) << c;
    EXPECT_LT(e.tail<3>().norm(), 1e-9) << c;
  }
}

// The studio stand-in (sim-like geometry, σ = 0.2 px, the floor view as world): focal lengths within 4σ of their
// reported σ, every camera pose within the 99.9 % Mahalanobis bound of its own covariance (χ²(6) < 22.46; the σs are
// validated by ReportedSigmasMatchErrorsOverSeeds), and 2·cost inside the central 99.9 % of χ²(dof). The issue's
// 0.05° / 1 mm are printed: this geometry gives σ ≈ 1–2 mm, so they are not a property of the estimator here
// (see sim_calibration_test.cc for the simulated default studio).
TEST(SyntheticCalibration, StudioAccuracyAndChiSquare) {
  const double sigma = 0.2;
  const SyntheticScene scene = MakeSyntheticScene(Studio(testing::TestSeed(), sigma));
  const CalibrationResult r = Calibrate(scene.data);
  const BundleAdjustmentSummary& s = r.summary;
  const double dof = s.degrees_of_freedom;
  std::printf("2·cost %.1f, dof %.0f, χ² 0.05%%..99.95%% [%.1f, %.1f], RMS %.4f px, %zu rejected\n", 2 * s.final_cost,
              dof, ChiSquareQuantile(dof, 0.0005), ChiSquareQuantile(dof, 0.9995), s.rms_px, s.rejected.size());
  EXPECT_GT(2 * s.final_cost, ChiSquareQuantile(dof, 0.0005));
  EXPECT_LT(2 * s.final_cost, ChiSquareQuantile(dof, 0.9995));
  for (int c = 0; c < scene.data.NumCameras(); ++c) {
    const double f_err = std::abs(r.estimate.intrinsics[c][0] / scene.truth.intrinsics[c][0] - 1);
    std::printf("cam %d: focal σ %.4f %%\n", c,
                100 * std::sqrt(s.intrinsics_covariance[c](0, 0)) / scene.truth.intrinsics[c][0]);
    const Eigen::Matrix<double, 6, 1> e = PoseError(r.estimate.T_world_cam[c], scene.truth.T_world_cam[c]);
    std::printf("cam %d: focal %.4f %%, rotation %.4f deg, position %.3f mm\n", c, 100 * f_err,
                e.head<3>().norm() * kRadToDeg, e.tail<3>().norm() * 1e3);
    // 4σ of the reported focal σ (the 0.1 % is ≈ 2σ in this geometry, see above).
    EXPECT_LT(std::abs(r.estimate.intrinsics[c][0] - scene.truth.intrinsics[c][0]),
              4 * std::sqrt(s.intrinsics_covariance[c](0, 0)))
        << c;
    EXPECT_LT(e.dot(s.pose_covariance[c].ldlt().solve(e)), 22.46) << c;
  }
}

// Reported σs against actual errors over independent seeds: for each camera, Σ_seeds eᵀ·Σ⁻¹·e of its pose (6 dof)
// and of its fx, fy, cx, cy (4 dof) is χ²(seeds·dof) distributed when the covariance is right; each sum must fall
// inside the central 99.8 % of that distribution (one camera's errors across seeds are independent; cameras within
// a seed are not, so each camera is tested on its own).
TEST(SyntheticCalibration, ReportedSigmasMatchErrorsOverSeeds) {
  constexpr int kSeeds = 6;
  SyntheticSceneOptions o = Studio(0, 0.2);
  o.num_cameras = 4;
  o.num_views = 16;
  std::vector<double> pose_chi2(o.num_cameras, 0), focal_chi2(o.num_cameras, 0);
  const std::uint64_t base = testing::TestSeed();
  for (int k = 0; k < kSeeds; ++k) {
    o.seed = base + k;
    const SyntheticScene scene = MakeSyntheticScene(o);
    const CalibrationResult r = Calibrate(scene.data);
    ASSERT_TRUE(r.summary.covariance_ok) << r.summary.covariance_message;
    for (int c = 0; c < o.num_cameras; ++c) {
      const Eigen::Matrix<double, 6, 1> e = PoseError(r.estimate.T_world_cam[c], scene.truth.T_world_cam[c]);
      pose_chi2[c] += e.dot(r.summary.pose_covariance[c].ldlt().solve(e));
      Eigen::Vector4d ek;
      for (int i = 0; i < 4; ++i) ek[i] = r.estimate.intrinsics[c][i] - scene.truth.intrinsics[c][i];
      const Eigen::Matrix4d Sk = r.summary.intrinsics_covariance[c].topLeftCorner<4, 4>();
      focal_chi2[c] += ek.dot(Sk.ldlt().solve(ek));
    }
  }
  for (int c = 0; c < o.num_cameras; ++c) {
    std::printf("cam %d: pose Σχ² %.1f (dof %d), K Σχ² %.1f (dof %d)\n", c, pose_chi2[c], 6 * kSeeds, focal_chi2[c],
                4 * kSeeds);
    EXPECT_GT(pose_chi2[c], ChiSquareQuantile(6 * kSeeds, 0.001)) << c;
    EXPECT_LT(pose_chi2[c], ChiSquareQuantile(6 * kSeeds, 0.999)) << c;
    EXPECT_GT(focal_chi2[c], ChiSquareQuantile(4 * kSeeds, 0.001)) << c;
    EXPECT_LT(focal_chi2[c], ChiSquareQuantile(4 * kSeeds, 0.999)) << c;
  }
}

// Gross outliers (1 % of the points moved by 15–30 px, i.e. ≥ 75σ) are rejected and reported per camera and view,
// and the estimate keeps the bounds of the clean studio (focal within 4σ, pose within its covariance's 99.9 %).
TEST(SyntheticCalibration, OutliersRejectedAndReported) {
  SyntheticScene scene = MakeSyntheticScene(Studio(testing::TestSeed(), 0.2));
  std::mt19937_64 rng = testing::TestRng();
  std::uniform_real_distribution<double> u(0, 1);
  std::set<std::tuple<int, int, int>> planted;
  for (PatternObservation& o : scene.data.observations) {
    for (std::size_t i = 0; i < o.point_ids.size(); ++i) {
      if (u(rng) < 0.01) {
        const double a = 2 * M_PI * u(rng), d = 15 + 15 * u(rng);
        o.image_points[i] += d * Eigen::Vector2d(std::cos(a), std::sin(a));
        planted.insert({o.camera, o.view, o.point_ids[i]});
      }
    }
  }
  const CalibrationResult r = Calibrate(scene.data);
  std::set<std::tuple<int, int, int>> rejected;
  for (const RejectedPoint& p : r.summary.rejected) rejected.insert({p.camera, p.view, p.point_id});
  std::printf("%zu planted, %zu rejected\n", planted.size(), rejected.size());
  for (const auto& p : planted)
    EXPECT_TRUE(rejected.count(p)) << std::get<0>(p) << " " << std::get<1>(p) << " " << std::get<2>(p);
  // A clean point is rejected with probability exp(−12.5) per point at 5σ: at most a couple in ~15 000.
  EXPECT_LE(rejected.size(), planted.size() + 2);
  for (int c = 0; c < scene.data.NumCameras(); ++c) {
    EXPECT_LT(std::abs(r.estimate.intrinsics[c][0] - scene.truth.intrinsics[c][0]),
              4 * std::sqrt(r.summary.intrinsics_covariance[c](0, 0)))
        << c;
    const Eigen::Matrix<double, 6, 1> e = PoseError(r.estimate.T_world_cam[c], scene.truth.T_world_cam[c]);
    EXPECT_LT(e.dot(r.summary.pose_covariance[c].ldlt().solve(e)), 22.46) << c;
  }
}

// The floor view places the world. Taken for the floor view, a board held in the air puts the other boards and
// cameras below the floor: calibrate says so in one note (a floor view not recorded, issue 23's failure mode: the
// session's view 0 is then the next board pose). The true floor view gives no such note.
TEST(SyntheticCalibration, AWorldPlacedByABoardInTheAirIsNamed) {
  SyntheticSceneOptions o = Studio(testing::TestSeed(), 0.2);
  o.num_cameras = 4;
  o.num_views = 16;
  SyntheticScene scene = MakeSyntheticScene(o);
  ASSERT_TRUE(scene.data.world_reference);
  const auto note_of = [](const CalibrationResult& r) {
    for (const std::string& n : r.notes)
      if (n.rfind("the world looks misplaced", 0) == 0) return n;
    return std::string();
  };
  EXPECT_EQ(note_of(Calibrate(scene.data)), "");
  // The view with the highest board, taken for the floor view (its pose as the floor's).
  int high = 1;
  for (int v = 1; v < scene.data.NumViews(); ++v)
    if (scene.truth.T_world_pattern[v] && scene.truth.T_world_pattern[v]->translation.z() >
                                              scene.truth.T_world_pattern[high]->translation.z())
      high = v;
  ASSERT_GT(scene.truth.T_world_pattern[high]->translation.z(), 0.5);
  scene.data.world_reference->view = high;
  const std::string note = note_of(Calibrate(scene.data));
  EXPECT_NE(note.find("views put the board below the floor"), std::string::npos) << note;
  EXPECT_NE(note.find("was " + ViewName(scene.data, high) + " the board lying on the floor?"), std::string::npos)
      << note;
}

// Without a floor view the world is camera 0's frame: it comes out exactly at the identity, and the others match the
// truth moved into that frame.
TEST(SyntheticCalibration, WorldIsFirstCameraWithoutReferenceView) {
  SyntheticSceneOptions o = Studio(testing::TestSeed(), 0.0);
  o.num_cameras = 3;
  o.num_views = 12;
  o.floor_view = false;
  const SyntheticScene scene = MakeSyntheticScene(o);
  ASSERT_FALSE(scene.data.world_reference);
  const CalibrationResult r = Calibrate(scene.data);
  EXPECT_EQ(r.estimate.T_world_cam[0].translation, Eigen::Vector3d::Zero());
  EXPECT_EQ(r.estimate.T_world_cam[0].rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  const Rigid3d T_cam0_world = scene.truth.T_world_cam[0].Inverse();
  for (int c = 1; c < 3; ++c) {
    const Eigen::Matrix<double, 6, 1> e =
        PoseError(r.estimate.T_world_cam[c], T_cam0_world * scene.truth.T_world_cam[c]);
    EXPECT_LT(e.norm(), 1e-8) << c;
  }
}

}  // namespace
}  // namespace lightcap::calib
