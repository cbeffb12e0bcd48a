// The simulated default studio (30 probes, 6 witnesses, marker noise 0.1–0.3 px) registered and compared with
// truth/truth.yaml: with the true witness cameras (registration alone) and end to end with the cameras that
// calib::Calibrate estimates from the same session.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "host/register/probe_registration.h"
#include "tests/host/register/sim_session.h"

namespace lightcap::reg {
namespace {

using testing::Chi2Band;
using testing::MakeSimSession;
using testing::PoseError;
using testing::SimSession;

constexpr double kRadToDeg = 180.0 / M_PI;

// With the true witnesses, the only error is the marker noise, and the covariance is H⁻¹ of the whitened problem:
//  * Σ eᵀΣ⁻¹e over every probe and seed is χ²(6·probes·seeds) when the covariance is right (the noise of different
//    probes is independent): it must fall in the central 99.8 % (z = 3.09);
//  * per probe, eᵀΣ⁻¹e below the 99.99 % point of χ²(6), 27.86;
//  * no capture fails or rejects a detection (the rig is still for the simulated window, no ghosts).
// The bars, 1 mm and 0.05°, asserted at both noise levels: the rig pose's σ is what the rig's geometry
// gives (markers 0.25 m from its centre, 30 frames in the default 1 s window at 30 fps, 3–6 cameras 3–5 m away). At
// 0.1 px the worst probe's σ is ≈ 0.012° and 0.06 mm, the bars ≥ 4σ; at 0.3 px the worst (3 cameras) has
// σ ≈ 0.035° and 0.18 mm: 1 mm is > 5σ, but 0.05° is only ≈ 1.4σ (total over the three axes) for the few
// worst-placed probes and ≥ 2σ for the rest — this is the tightest assertion of the suite, met by the estimator's
// statistics (Σχ² in band) rather than by margin. A smaller window (fewer frames) does not meet it: at 5 frames the
// worst σ was 0.09°.
void CheckTrueWitnesses(double marker_px, const std::vector<uint64_t>& seeds) {
  double chi2 = 0, worst_mm = 0, worst_deg = 0, worst_sigma_deg = 0, worst_sigma_mm = 0;
  int n = 0, within_bars = 0;
  for (uint64_t seed : seeds) {
    SimSession s = MakeSimSession(seed, marker_px, "true" + std::to_string(seed));
    for (const session::ProbeCapture& c : s.captures.captures) {
      const RigPoseEstimate e =
          EstimateRigPose(*s.studio.rig, s.true_cams, s.log.Window(c.capture_timestamp_ns, RegistrationOptions{}.window_s), {});
      ASSERT_TRUE(e.ok) << "seed " << seed << " probe " << c.probe_index << ": " << e.problem;
      const Eigen::Matrix<double, 6, 1> err = PoseError(e.T_world_rig, s.truth.probes[c.probe_index].T_world_rig);
      const double chi2_probe = err.dot(e.covariance.ldlt().solve(err));
      chi2 += chi2_probe;
      ++n;
      const double mm = err.tail<3>().norm() * 1e3, deg = err.head<3>().norm() * kRadToDeg;
      worst_mm = std::max(worst_mm, mm);
      worst_deg = std::max(worst_deg, deg);
      worst_sigma_deg = std::max(worst_sigma_deg, std::sqrt(e.covariance.topLeftCorner<3, 3>().trace()) * kRadToDeg);
      worst_sigma_mm = std::max(worst_sigma_mm, std::sqrt(e.covariance.bottomRightCorner<3, 3>().trace()) * 1e3);
      within_bars += mm < 1 && deg < 0.05;
      EXPECT_LT(chi2_probe, 27.86) << "seed " << seed << " probe " << c.probe_index;
      EXPECT_LT(mm, 1.0) << "seed " << seed << " probe " << c.probe_index;
      EXPECT_LT(deg, 0.05) << "seed " << seed << " probe " << c.probe_index;
      EXPECT_TRUE(e.rejected.empty()) << "seed " << seed << " probe " << c.probe_index << ": "
                                      << e.rejected.front().second;
    }
    std::filesystem::remove_all(s.dir);
  }
  double lo, hi;
  Chi2Band(6.0 * n, 3.09, &lo, &hi);
  std::printf(
      "marker σ %.1f px, %d probes: worst error %.3f mm, %.4f deg (worst σ %.3f mm, %.4f deg); %d of %d within "
      "1 mm and 0.05 deg; Σχ² %.1f (dof %d, band [%.1f, %.1f])\n",
      marker_px, n, worst_mm, worst_deg, worst_sigma_mm, worst_sigma_deg, within_bars, n, chi2, 6 * n, lo, hi);
  EXPECT_GT(chi2, lo);
  EXPECT_LT(chi2, hi);
}

TEST(SimulatedRegistration, TrueWitnessesAtMarkerNoise03px) { CheckTrueWitnesses(0.3, {1, 2, 3}); }
TEST(SimulatedRegistration, TrueWitnessesAtMarkerNoise01px) { CheckTrueWitnesses(0.1, {4, 5}); }

// The sphere model (docs/registration.md "Sphere model"): the simulator's features are the markers' silhouette
// centroids (sim/observation.h), outwards of the centres' projections by up to ~0.2 px. At 0.02 px of centroid
// noise that offset is many σ: read as centres (sphere_model off) the poses are biased and Σχ² of the pose errors
// over the probes leaves its band far above; with the model Σχ² is in the central 99.8 % of χ²(6·probes) and the
// marker residuals' Σ(r/σ)² in that of χ²(2n − 6) summed (white residuals), as with exact centres.
TEST(SimulatedRegistration, SphereModelMakesSilhouetteCentroidsConsistent) {
  SimSession s = MakeSimSession(6, 0.02, "sphere");
  double chi2_pose[2] = {0, 0}, chi2_residual[2] = {0, 0}, dof_residual[2] = {0, 0}, max_offset = 0;
  int n = 0;
  for (const bool model : {true, false}) {
    RegistrationOptions options;
    options.sphere_model = model;
    for (const session::ProbeCapture& c : s.captures.captures) {
      const std::vector<MarkerObservation> obs = s.log.Window(c.capture_timestamp_ns, options.window_s);
      const RigPoseEstimate e = EstimateRigPose(*s.studio.rig, s.true_cams, obs, options);
      ASSERT_TRUE(e.ok) << "probe " << c.probe_index << ": " << e.problem;
      const Eigen::Matrix<double, 6, 1> err = PoseError(e.T_world_rig, s.truth.probes[c.probe_index].T_world_rig);
      chi2_pose[model ? 0 : 1] += err.dot(e.covariance.ldlt().solve(err));
      for (std::size_t k = 0; k < e.used.size(); ++k) {
        chi2_residual[model ? 0 : 1] += (e.residual_px[k] / obs[e.used[k].observation].sigma_px).squaredNorm();
        if (model) max_offset = std::max(max_offset, e.sphere_offset_px[k].norm());
      }
      dof_residual[model ? 0 : 1] += 2.0 * e.used.size() - 6.0;
      n += model ? 1 : 0;
    }
  }
  double lo, hi, rlo, rhi;
  Chi2Band(6.0 * n, 3.09, &lo, &hi);
  Chi2Band(dof_residual[0], 3.09, &rlo, &rhi);
  std::printf("%d probes, largest sphere offset %.3f px; pose Σχ² with the model %.1f, without %.1f (band [%.1f, %.1f]);"
              " residual χ²/dof with %.3f, without %.3f\n",
              n, max_offset, chi2_pose[0], chi2_pose[1], lo, hi, chi2_residual[0] / dof_residual[0],
              chi2_residual[1] / dof_residual[1]);
  EXPECT_GT(max_offset, 0.05);  // the offsets are real at this scale: 2.5 σ and more
  EXPECT_GT(chi2_pose[0], lo);
  EXPECT_LT(chi2_pose[0], hi);
  EXPECT_GT(chi2_residual[0], rlo);
  EXPECT_LT(chi2_residual[0], rhi);
  EXPECT_GT(chi2_pose[1], hi) << "without the sphere model the centroid offsets should bias the poses";
  std::filesystem::remove_all(s.dir);
}

// End to end: the witnesses as `lightcap calibrate` writes them (calibration.yaml with pose_sigma and
// intrinsics_sigma), the probes registered with them. The scenario's studio.yaml T_rig_cam is a nominal value off the
// truth (rig_nominal_error, for the hand-eye step), so the probe camera is composed here with the true T_rig_cam (σ 0):
// what is tested is the registration and the propagation of the witnesses' covariance.
// The calibration's errors are common to every probe, so the probes' errors are correlated and no sum over probes is
// χ²; per probe, eᵀΣ⁻¹e must stay below the 99.99 % point of χ²(6), 27.86. calibration.yaml holds each camera's
// marginal σs only, and registration takes them as independent (docs/registration.md "Method" 6): the cameras'
// errors are in fact strongly correlated (one bundle adjustment, one gauge) and partly cancel at the rig, so the
// propagated σ is conservative; the mean eᵀΣ⁻¹e is printed (6 when Σ were exact). The 1 mm / 0.05° bars
// are printed, not asserted (see docs/registration.md "Accuracy").
TEST(SimulatedRegistration, CalibratedWitnessesEndToEnd) {
  SimSession s = MakeSimSession(1, 0.3, "e2e");
  const session::SessionPaths paths(s.dir);
  std::string problem;
  const std::vector<WitnessCamera> cams = testing::CalibrateWitnesses(s, &problem);
  ASSERT_TRUE(problem.empty()) << problem;
  ASSERT_EQ(cams.size(), s.true_cams.size());
  const MarkerLog log(paths, cams);
  EXPECT_EQ(ResolveRigCam(paths, s.studio, std::nullopt).source, "studio");
  RigCamPrior rig_cam;
  rig_cam.T_rig_cam = s.truth.T_rig_cam;
  rig_cam.source = "hand_eye";
  const ProbeRegistration run = RegisterProbes(*s.studio.rig, cams, log, s.captures, rig_cam, {});
  EXPECT_EQ(run.num_failed, 0);
  double worst_mm = 0, worst_deg = 0, worst_chi2 = 0, sum_chi2 = 0, worst_sigma_mm = 0, worst_sigma_deg = 0;
  for (const ProbePose& p : run.probes) {
    ASSERT_TRUE(p.rig.ok) << "probe " << p.index << ": " << p.rig.problem;
    const session::TruthProbe& t = s.truth.probes[p.index];
    for (const auto& [e, cov] : {std::pair{PoseError(p.rig.T_world_rig, t.T_world_rig), p.rig.covariance},
                                 std::pair{PoseError(p.T_world_cam, t.T_world_probe), p.covariance}}) {
      const double chi2 = e.dot(cov.ldlt().solve(e));
      EXPECT_LT(chi2, 27.86) << "probe " << p.index << ": " << e.tail<3>().norm() * 1e3 << " mm, "
                             << e.head<3>().norm() * kRadToDeg << " deg";
    }
    const Eigen::Matrix<double, 6, 1> e = PoseError(p.T_world_cam, t.T_world_probe);
    const double chi2 = e.dot(p.covariance.ldlt().solve(e));
    worst_chi2 = std::max(worst_chi2, chi2);
    sum_chi2 += chi2;
    worst_mm = std::max(worst_mm, e.tail<3>().norm() * 1e3);
    worst_deg = std::max(worst_deg, e.head<3>().norm() * kRadToDeg);
    worst_sigma_mm = std::max(worst_sigma_mm, std::sqrt(p.covariance.bottomRightCorner<3, 3>().trace()) * 1e3);
    worst_sigma_deg = std::max(worst_sigma_deg, std::sqrt(p.covariance.topLeftCorner<3, 3>().trace()) * kRadToDeg);
  }
  std::printf(
      "end to end, 30 probes: worst error %.3f mm, %.4f deg (issue bars 1 mm, 0.05 deg: %s); worst σ %.3f mm, "
      "%.4f deg; χ²(6) worst %.2f, mean %.2f\n",
      worst_mm, worst_deg, worst_mm < 1 && worst_deg < 0.05 ? "met" : "NOT met", worst_sigma_mm, worst_sigma_deg,
      worst_chi2, sum_chi2 / run.probes.size());
  // The bars end to end: the worst probe's propagated σ is ≈ 0.5 mm and 0.04° (calibration and marker
  // noise), so 1 mm is 2σ and 0.05° 1.2σ for it; the errors are smaller than the σs of the worst-seen probes.
  EXPECT_LT(worst_mm, 1.0);
  EXPECT_LT(worst_deg, 0.05);
  // The written file: every registered probe, no NaN anywhere.
  const std::vector<std::string> files =
      WriteRegistrationOutputs(run, *s.studio.rig, cams, rig_cam, "out/calibration.yaml", paths.OutDir());
  EXPECT_EQ(files.size(), 3u);
  const std::string yaml = ProbePosesYaml(run, *s.studio.rig, cams, rig_cam, "out/calibration.yaml");
  EXPECT_EQ(yaml.find("nan"), std::string::npos);
  EXPECT_NE(yaml.find("num_registered: 30"), std::string::npos);
  for (const std::string& f : files) EXPECT_TRUE(std::filesystem::exists(paths.OutDir() / f)) << f;
  std::filesystem::remove_all(s.dir);
}

// The end-to-end covariance over calibration seeds: with calibration.yaml's joint covariance (cross terms between
// cameras and between each camera's pose and intrinsics), registration's propagated covariance must describe the
// errors. Within one session every probe shares the calibration's error, so probes of one seed are not independent;
// one probe per seed (a different one each time) is, and Σ eᵀΣ⁻¹e over the seeds is χ²(6·seeds): in its central
// 99.8 % band. With the σs taken as independent (no joint covariance) the sum fell far below the band
// (conservative by ≈ 4× in σ).
TEST(SimulatedRegistration, EndToEndCovarianceIsConsistentOverSeeds) {
  const std::vector<uint64_t> seeds = {2, 3, 4, 5, 6};
  double chi2 = 0;
  for (uint64_t seed : seeds) {
    SimSession s = MakeSimSession(seed, 0.3, "e2e_seed" + std::to_string(seed));
    std::string problem;
    const std::vector<WitnessCamera> cams = testing::CalibrateWitnesses(s, &problem);
    ASSERT_TRUE(problem.empty()) << problem;
    ASSERT_EQ(cams.front().covariance_with.size(), cams.size()) << "calibration.yaml has no joint covariance";
    const MarkerLog log(session::SessionPaths(s.dir), cams);
    const int probe = static_cast<int>((seed * 7) % s.captures.captures.size());
    const session::ProbeCapture& c = s.captures.captures[probe];
    const RigPoseEstimate e = EstimateRigPose(*s.studio.rig, cams, log.Window(c.capture_timestamp_ns, 1.0), {});
    ASSERT_TRUE(e.ok) << e.problem;
    const Eigen::Matrix<double, 6, 1> err = PoseError(e.T_world_rig, s.truth.probes[probe].T_world_rig);
    const double chi2_probe = err.dot(e.covariance.ldlt().solve(err));
    std::printf("seed %llu probe %d: error %.3f mm, %.4f deg; σ %.3f mm, %.4f deg; χ²(6) %.2f\n",
                static_cast<unsigned long long>(seed), probe, err.tail<3>().norm() * 1e3,
                err.head<3>().norm() * kRadToDeg, std::sqrt(e.covariance.bottomRightCorner<3, 3>().trace()) * 1e3,
                std::sqrt(e.covariance.topLeftCorner<3, 3>().trace()) * kRadToDeg, chi2_probe);
    chi2 += chi2_probe;
    std::filesystem::remove_all(s.dir);
  }
  double lo, hi;
  Chi2Band(6.0 * seeds.size(), 3.09, &lo, &hi);
  std::printf("Σχ² over %zu seeds: %.2f (99.8 %% band [%.2f, %.2f])\n", seeds.size(), chi2, lo, hi);
  EXPECT_GT(chi2, lo);
  EXPECT_LT(chi2, hi);
}

}  // namespace
}  // namespace lightcap::reg
