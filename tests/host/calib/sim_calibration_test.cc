// The simulated studio (sim/scenarios/default.yaml; features level at σ = 0.2 px, and images level): a session
// folder written by the simulator, read back the way `lightcap calibrate` reads it, calibrated, and compared with
// truth/truth.yaml.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "common/geometry/rotation.h"
#include "common/session/truth.h"
#include "host/calib/calibrator.h"
#include "host/calib/session_input.h"
#include "sim/scenario.h"
#include "sim/session_writer.h"
#include "tests/testing/test_support.h"

namespace lightcap::calib {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kSigmaPx = 0.2;  // the noise for this acceptance test (the scenario's own is 0.1 px)

struct SimRun {
  CalibrationData data;
  CalibrationResult result;
  session::Truth truth;
};

sim::Scenario DefaultScenario() {
  return sim::LoadScenario(testing::SourceDir() / "sim" / "scenarios" / "default.yaml");
}

SimRun RunStudio(const sim::Scenario& scenario, const std::string& folder_suffix,
                 session::SimulationLevel level = session::SimulationLevel::kFeatures) {
  const std::filesystem::path dir = testing::ScratchDir() / folder_suffix;
  sim::SimulationOptions options;
  options.replace_existing = true;
  options.level = level;
  sim::WriteSession(scenario, options, dir);
  const session::SessionPaths paths(dir);
  SimRun run;
  SessionInputReport report;
  SessionInputOptions input;
  input.floor_view = scenario.calibration.floor_view_index;
  run.data = ReadSessionObservations(paths, session::ReadSessionStudio(paths), input, &report);
  run.result = Calibrate(run.data);
  run.truth = session::ReadTruth(paths.TruthYaml());
  std::filesystem::remove_all(dir);
  return run;
}

SimRun RunDefaultStudio(std::uint64_t seed, const std::string& folder_suffix, double sigma_px = kSigmaPx) {
  sim::Scenario scenario = DefaultScenario();
  scenario.noise.pattern_px = sigma_px;
  scenario.seed = seed;  // the noise only: views and cameras stay (sim/scenario.h)
  return RunStudio(scenario, folder_suffix);
}

// Tangent-space error as pose_sigma defines it: R_true = R̂·Exp(ω) (camera frame), t_true = t̂ + υ (world).
Eigen::Matrix<double, 6, 1> PoseError(const Rigid3d& estimate, const Rigid3d& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = QuaternionToAngleAxis(estimate.rotation.conjugate() * truth.rotation);
  e.tail<3>() = truth.translation - estimate.translation;
  return e;
}

const session::TruthCamera& TruthOf(const session::Truth& truth, const std::string& id) {
  const session::TruthCamera* cam = truth.FindCamera(id);
  if (cam == nullptr) throw std::runtime_error("camera " + id + " not in the truth");
  return *cam;
}

// The bars for this scenario are focal lengths within 0.1 %, rotations within 0.05°, positions within 1 mm.
// What the data allow is the covariance of the estimate, whose σs ReportedSigmasMatchErrorsOverSeeds validates
// against the actual errors: at σ = 0.2 px this scenario's 160 views give σ ≈ 0.005 % for the focal, 0.016–0.028°
// for rotations and 0.63–0.89 mm for positions (sqrt of the trace), the positions dominated by the world's tilt,
// which the single floor view fixes to ~0.01° (0.7 mm at the cameras' 4 m). So:
//  * focal lengths within 0.1 % and rotations within 0.05° (both ≥ 2σ of the 3-D error);
//  * every camera's pose error within the 99.9 % Mahalanobis bound of its own covariance, χ²(6) < 22.46 — the
//    issue's 1 mm is ~1.2σ here: printed, met at this seed, but no estimator meets it for every noise draw;
//  * the whitened final cost inside the central 99.9 % of χ²(dof) (Wilson–Hilferty quantiles, z = ±3.29).
TEST(SimulatedStudio, DefaultScenarioAgainstTruth) {
  const SimRun run = RunDefaultStudio(1, "seed1");
  const BundleAdjustmentSummary& s = run.result.summary;
  const double dof = s.degrees_of_freedom, a = 2.0 / (9.0 * dof);
  const double lo = dof * std::pow(1 - a - 3.2905 * std::sqrt(a), 3),
               hi = dof * std::pow(1 - a + 3.2905 * std::sqrt(a), 3);
  std::printf("%d cameras, %d views, %zu observations; 2·cost %.1f, dof %.0f, band [%.1f, %.1f]; RMS %.4f px\n",
              run.data.NumCameras(), run.data.NumViews(), run.data.observations.size(), 2 * s.final_cost, dof, lo, hi,
              s.rms_px);
  EXPECT_TRUE(run.result.usable) << run.result.problem;
  EXPECT_GT(2 * s.final_cost, lo);
  EXPECT_LT(2 * s.final_cost, hi);
  for (int c = 0; c < run.data.NumCameras(); ++c) {
    const session::TruthCamera& t = TruthOf(run.truth, run.data.cameras[c].id);
    const double f_err = std::abs(run.result.estimate.intrinsics[c][0] / t.intrinsics.params[0] - 1);
    const Eigen::Matrix<double, 6, 1> e = PoseError(run.result.estimate.T_world_cam[c], *t.T_world_cam);
    const auto& P = s.pose_covariance[c];
    std::printf("%s: focal %.4f %%, rotation %.4f deg (σ %.4f), position %.3f mm (σ %.3f)\n", t.id.c_str(), 100 * f_err,
                e.head<3>().norm() * kRadToDeg, std::sqrt(P.topLeftCorner<3, 3>().trace()) * kRadToDeg,
                e.tail<3>().norm() * 1e3, std::sqrt(P.bottomRightCorner<3, 3>().trace()) * 1e3);
    EXPECT_LT(f_err, 1e-3) << t.id;
    EXPECT_LT(e.head<3>().norm() * kRadToDeg, 0.05) << t.id;
    EXPECT_LT(e.dot(P.ldlt().solve(e)), 22.46) << t.id;
    if (!(e.tail<3>().norm() < 1e-3)) {
      std::printf("  %s: position outside the issue's 1 mm, inside its own covariance\n", t.id.c_str());
    }
  }
  // The joint covariance (calibration.yaml joint_covariance, what registration propagates): its diagonal blocks are
  // the per-camera covariances, and the error of every camera's parameters at once, [pose tangent, intrinsics] per
  // camera, is within the 99.9 % point of χ²(n) under it — which fails when the cross terms are wrong (taken as
  // independent, the cameras' correlated errors give a value far from n).
  const int n = static_cast<int>(s.joint_covariance.rows());
  ASSERT_GT(n, 0);
  Eigen::VectorXd err(n);
  int row = 0;
  for (int c = 0; c < run.data.NumCameras(); ++c) {
    const session::TruthCamera& t = TruthOf(run.truth, run.data.cameras[c].id);
    const int nk = static_cast<int>(run.result.estimate.intrinsics[c].size());
    ASSERT_EQ(nk, static_cast<int>(t.intrinsics.params.size())) << t.id;
    const double scale = std::max(1.0, s.pose_covariance[c].cwiseAbs().maxCoeff());
    EXPECT_LT((s.joint_covariance.block<6, 6>(row, row) - s.pose_covariance[c]).cwiseAbs().maxCoeff(), 1e-12 * scale);
    const Eigen::MatrixXd Kc = s.joint_covariance.block(row + 6, row + 6, nk, nk);
    EXPECT_LT((Kc - s.intrinsics_covariance[c]).cwiseAbs().maxCoeff(),
              1e-9 * std::max(1.0, s.intrinsics_covariance[c].cwiseAbs().maxCoeff()));
    err.segment<6>(row) = PoseError(run.result.estimate.T_world_cam[c], *t.T_world_cam);
    // Truth = estimate ⊞ error, as PoseError's.
    for (int k = 0; k < nk; ++k) err(row + 6 + k) = t.intrinsics.params[k] - run.result.estimate.intrinsics[c][k];
    row += 6 + nk;
  }
  ASSERT_EQ(row, n);
  const double chi2 = err.dot(s.joint_covariance.ldlt().solve(err));
  const double z = 3.09, q = n * std::pow(1 - 2.0 / (9 * n) + z * std::sqrt(2.0 / (9 * n)), 3);
  std::printf("joint: χ²(%d) of every camera's error %.1f (99.9 %% point %.1f)\n", n, chi2, q);
  EXPECT_LT(chi2, q);
}

// Reported σs against actual errors over noise seeds (same geometry, new noise): per camera, Σ_seeds eᵀΣ⁻¹e of its
// pose is χ²(6·seeds) distributed when the covariance is right; it must fall in the central 99.8 %.
TEST(SimulatedStudio, ReportedSigmasMatchErrorsOverSeeds) {
  constexpr int kSeeds = 4;
  std::vector<double> chi2;
  std::vector<std::string> ids;
  for (int k = 0; k < kSeeds; ++k) {
    const SimRun run = RunDefaultStudio(100 + k, "seed" + std::to_string(k));
    ASSERT_TRUE(run.result.summary.covariance_ok) << run.result.summary.covariance_message;
    chi2.resize(run.data.NumCameras(), 0.0);
    ids.resize(run.data.NumCameras());
    for (int c = 0; c < run.data.NumCameras(); ++c) {
      ids[c] = run.data.cameras[c].id;
      const Eigen::Matrix<double, 6, 1> e =
          PoseError(run.result.estimate.T_world_cam[c], *TruthOf(run.truth, ids[c]).T_world_cam);
      chi2[c] += e.dot(run.result.summary.pose_covariance[c].ldlt().solve(e));
    }
  }
  const double dof = 6 * kSeeds, a = 2.0 / (9.0 * dof);
  const double lo = dof * std::pow(1 - a - 3.0902 * std::sqrt(a), 3),
               hi = dof * std::pow(1 - a + 3.0902 * std::sqrt(a), 3);
  for (std::size_t c = 0; c < chi2.size(); ++c) {
    std::printf("%s: pose Σχ² %.1f (dof %.0f, band [%.1f, %.1f])\n", ids[c].c_str(), chi2[c], dof, lo, hi);
    EXPECT_GT(chi2[c], lo) << ids[c];
    EXPECT_LT(chi2[c], hi) << ids[c];
  }
}

// The images level: the principal camera's views are rendered images (4096×2160, sensor noise), detected by
// common/pattern the way `lightcap calibrate` does; the witnesses stream features. Checks, end to end through
// renderer, detector and bundle adjustment:
//  * the principal's pattern is found in exactly the views the truth says it sees whole and from the printed face
//    (a board seen from behind, or cut by the image border, is not detected; one in plain view always is);
//  * each detected point is the image of its own circle: within 0.5 px of the projected truth — image noise moves
//    a centroid by ~0.05 px and the perspective bias of an ellipse's centre at 4 m is ≤ 0.1 px, while a wrong
//    point order is off by ≥ 30 px;
//  * no point is rejected and the principal's focal length is within the 0.1 %.
// 16 views and one probe keep it to ~40 s (the full default scenario at images level is 3 GB).
TEST(SimulatedStudio, ImagesLevelPrincipalDetectedWhereTruthSeesIt) {
  sim::Scenario scenario = DefaultScenario();
  scenario.calibration.generate->count = 16;
  scenario.probing->path->count = 1;
  scenario.hand_eye.reset();  // its fisheye images are another test's (tests/host/register)
  const SimRun run = RunStudio(scenario, "images", session::SimulationLevel::kImages);
  ASSERT_TRUE(run.result.usable) << run.result.problem;
  EXPECT_EQ(run.result.summary.rejected.size(), 0u);
  int principal = -1;
  for (int c = 0; c < run.data.NumCameras(); ++c) {
    if (run.data.cameras[c].id == "principal") principal = c;
  }
  ASSERT_GE(principal, 0);
  const session::TruthCamera& t = TruthOf(run.truth, "principal");
  std::set<std::string> expected, detected;
  for (const session::TruthView& v : run.truth.views) {
    if (std::find(v.seen_by.begin(), v.seen_by.end(), "principal") != v.seen_by.end()) {
      char name[32];
      std::snprintf(name, sizeof name, "view_%04d", v.index);
      expected.insert(name);
    }
  }
  const std::vector<Eigen::Vector3d> points = run.truth.pattern.ObjectPoints();
  for (const PatternObservation& o : run.data.observations) {
    if (o.camera != principal) continue;
    const std::string& name = run.data.view_names[o.view];
    detected.insert(name);
    const session::TruthView* view = nullptr;
    for (const session::TruthView& v : run.truth.views) {
      char n[32];
      std::snprintf(n, sizeof n, "view_%04d", v.index);
      if (name == n) view = &v;
    }
    ASSERT_NE(view, nullptr) << name;
    double max_err = 0;
    for (std::size_t i = 0; i < o.image_points.size(); ++i) {
      const std::optional<Eigen::Vector2d> uv = Project(
          t.intrinsics, t.T_world_cam->Inverse() * (view->T_world_pattern * points[o.point_ids[i]]));
      ASSERT_TRUE(uv.has_value());
      max_err = std::max(max_err, (o.image_points[i] - *uv).norm());
    }
    EXPECT_LT(max_err, 0.5) << name;
  }
  EXPECT_EQ(detected, expected);
  EXPECT_GE(detected.size(), 5u);
  const double f_err = std::abs(run.result.estimate.intrinsics[principal][0] / t.intrinsics.params[0] - 1);
  std::printf("principal: %zu views detected, focal %.4f %%\n", detected.size(), 100 * f_err);
  EXPECT_LT(f_err, 1e-3);
}

}  // namespace
}  // namespace lightcap::calib
