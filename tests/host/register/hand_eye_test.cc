// Tests of the hand-eye calibration of T_rig_cam (host/register/hand_eye.h) on the simulated default studio: the
// true witnesses (accuracy, σ consistency over seeds), the witnesses as `lightcap calibrate` finds them, the images
// level (the board detected in handeye/capture_NNNN.png), the written file read back by registration, and the
// one-line errors of a session without a usable hand-eye phase.
#include "host/register/hand_eye.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include "common/base/error.h"
#include "common/session/handeye_files.h"
#include "host/calib/session_input.h"
#include "host/register/probe_registration.h"
#include "sim/scenario.h"
#include "sim/session_writer.h"
#include "tests/host/register/sim_session.h"
#include "tests/testing/test_support.h"

namespace lightcap::host {
namespace {

using reg::testing::Chi2Band;
using reg::testing::MakeSimSession;
using reg::testing::PoseError;
using reg::testing::SimSession;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// 99.99 % point of χ²(6): one estimate beyond it is a < 0.01 % false alarm when the covariance is right.
constexpr double kChi2Six9999 = 27.86;

struct Solved {
  HandEyeResult result;
  Eigen::Matrix<double, 6, 1> error;
  double chi2 = 0;
};

Solved Solve(const SimSession& s, const std::vector<reg::WitnessCamera>& cams) {
  const session::SessionPaths paths(s.dir);
  const HandEyeInput input = ReadHandEyeInput(paths, s.studio, cams, {});
  Solved out;
  out.result = SolveHandEye(input, {});
  out.error = PoseError(out.result.T_rig_cam, s.truth.T_rig_cam);
  out.chi2 = out.error.dot(out.result.covariance.ldlt().solve(out.error));
  return out;
}

// The default studio at its noise (pattern 0.1 px, markers 0.3 px), true witness cameras: the bars (1 mm,
// 0.05°) and the estimate within its own covariance. The per-coordinate RMS must match the injected σ within
// 5/√(2n) relative (n points, 2 coordinates each: the RMS's relative σ is 1/√(2·2n)... bounded generously at 5σ).
TEST(HandEye, TrueWitnessesRecoverTRigCam) {
  SimSession s = MakeSimSession(1, 0.3, "he-true");
  const Solved r = Solve(s, s.true_cams);
  EXPECT_EQ(r.result.usable_stations, 8);
  const double mm = r.error.tail<3>().norm() * 1e3;
  const double deg = r.error.head<3>().norm() * kRadToDeg;
  const Eigen::Matrix<double, 6, 1> sigma = r.result.PoseSigma();
  std::printf(
      "hand-eye, true witnesses: error %.4f mm, %.5f deg; σ %.4f mm, %.5f deg; χ²(6) %.2f; RMS probe %.3f px, "
      "markers %.3f px, witness pattern %.4f px; %d iterations\n",
      mm, deg, sigma.tail<3>().norm() * 1e3, sigma.head<3>().norm() * kRadToDeg, r.chi2, r.result.rms_probe_px,
      r.result.rms_witness_markers_px, r.result.rms_witness_pattern_px, r.result.iterations);
  EXPECT_LT(mm, 1.0);
  EXPECT_LT(deg, 0.05);
  EXPECT_LT(r.chi2, kChi2Six9999);
  const int probe_coords = 2 * 8 * 44;
  EXPECT_NEAR(r.result.rms_probe_px / 0.1, 1.0, 5.0 / std::sqrt(2.0 * probe_coords));
  EXPECT_GT(r.result.rms_witness_markers_px, 0.0);
  EXPECT_LT(r.result.rms_witness_markers_px, 0.3 * 1.2);
  for (const HandEyeStationResult& st : r.result.stations) {
    EXPECT_TRUE(st.used) << st.problem;
    EXPECT_EQ(st.probe_points, 44);
    EXPECT_GE(st.markers, 3);
  }
  // The file `lightcap register` reads: the same T_rig_cam and covariance, no NaN.
  const std::filesystem::path file = s.dir / "out" / "hand_eye.yaml";
  WriteHandEyeFile(r.result, file);
  const reg::RigCamPrior prior = reg::ReadHandEyeFile(file);
  EXPECT_EQ(prior.T_rig_cam.translation, r.result.T_rig_cam.translation);
  EXPECT_TRUE(prior.covariance.isApprox(r.result.covariance, 1e-15));
  EXPECT_EQ(HandEyeToYaml(r.result).find("nan"), std::string::npos);
  std::filesystem::remove_all(s.dir);
}

// σ consistency: the sum of eᵀΣ⁻¹e over independent noise seeds is χ²(6·seeds); it must lie in the two-sided
// 99.9 % band (z = 3.29). A covariance too small (or a biased estimate) pushes the sum above, too large below.
TEST(HandEye, CovarianceIsConsistentOverSeeds) {
  const std::vector<uint64_t> seeds = {2, 3, 4, 5};
  double sum = 0;
  for (const uint64_t seed : seeds) {
    SimSession s = MakeSimSession(seed, 0.3, "he-seed" + std::to_string(seed));
    const Solved r = Solve(s, s.true_cams);
    std::printf("seed %llu: error %.4f mm, %.5f deg, χ²(6) %.2f\n", static_cast<unsigned long long>(seed),
                r.error.tail<3>().norm() * 1e3, r.error.head<3>().norm() * kRadToDeg, r.chi2);
    sum += r.chi2;
    std::filesystem::remove_all(s.dir);
  }
  double lo = 0, hi = 0;
  Chi2Band(6.0 * seeds.size(), 3.29, &lo, &hi);
  EXPECT_GT(sum, lo);
  EXPECT_LT(sum, hi);
  std::printf("Σχ² over %zu seeds: %.2f (99.9 %% band [%.2f, %.2f])\n", seeds.size(), sum, lo, hi);
}

// End to end: the witnesses from `lightcap calibrate` (calibration.yaml with pose_sigma and intrinsics_sigma),
// T_rig_cam within its covariance that includes the witnesses' propagated σ.
TEST(HandEye, CalibratedWitnessesWithinTheirCovariance) {
  SimSession s = MakeSimSession(1, 0.3, "he-calibrated");
  std::string problem;
  const std::vector<reg::WitnessCamera> cams = reg::testing::CalibrateWitnesses(s, &problem);
  ASSERT_TRUE(problem.empty()) << problem;
  const Solved r = Solve(s, cams);
  const Eigen::Matrix<double, 6, 1> sigma = r.result.PoseSigma();
  std::printf(
      "hand-eye, calibrated witnesses: error %.4f mm, %.5f deg; σ %.4f mm, %.5f deg (problem only %.4f mm, "
      "%.5f deg); χ²(6) %.2f\n",
      r.error.tail<3>().norm() * 1e3, r.error.head<3>().norm() * kRadToDeg, sigma.tail<3>().norm() * 1e3,
      sigma.head<3>().norm() * kRadToDeg,
      std::sqrt(r.result.covariance_problem.bottomRightCorner<3, 3>().trace()) * 1e3,
      std::sqrt(r.result.covariance_problem.topLeftCorner<3, 3>().trace()) * kRadToDeg, r.chi2);
  EXPECT_EQ(r.result.usable_stations, 8);
  EXPECT_LT(r.chi2, kChi2Six9999);
  std::filesystem::remove_all(s.dir);
}

// Images level: the probe's view of the board is handeye/capture_NNNN.png (8-bit Kannala–Brandt renders), detected
// with common/pattern in ReadHandEyeInput; the witnesses' detections stay in the log. Every station where the truth
// says the probe sees the whole board must be detected, with all 44 points; the others are skipped with a one-line
// problem naming the station and its image. Tolerances: the image detections carry the calibration's default σ
// (0.5 px, calib::SessionInputOptions), which is what the covariance is built on; the detections' actual error against
// the truth's projection is measured and printed (it must stay below that σ, else the covariance would be too small).
// The bars 1 mm / 0.05° are the issue's; with ~8 stations × 44 points at 0.5 px the reported σ is ~5× the
// features-level one (0.124 mm, 0.015° at 0.1 px), i.e. ~0.6 mm, 0.075° per √trace. The χ²(6) bound at the 99.99 %
// point holds whatever σ the detections really have, as long as it is ≤ the assumed one and unbiased.
TEST(HandEye, ImagesLevelDetectsTheBoardWhereTruthSeesIt) {
  SimSession s = MakeSimSession(1, 0.3, "he-images", session::SimulationLevel::kImages, [](sim::Scenario* sc) {
    sc->calibration.generate->count = 4;  // the calibration phase is not used here: fewer renders
    sc->probing->path->count = 1;
  });
  const session::SessionPaths paths(s.dir);
  ASSERT_FALSE(std::filesystem::exists(paths.HandEyePointsYaml()));
  ASSERT_TRUE(s.truth.hand_eye.has_value());
  const session::TruthHandEye& he = *s.truth.hand_eye;
  const auto t0 = std::chrono::steady_clock::now();
  const HandEyeInput input = ReadHandEyeInput(paths, s.studio, s.true_cams, {});
  const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(input.stations.size(), he.stations.size());
  ASSERT_EQ(he.probe_sees_pattern.size(), he.stations.size());
  const session::TruthCamera* probe = s.truth.FindCamera(input.probe_id);
  ASSERT_NE(probe, nullptr);
  const std::vector<Eigen::Vector3d> object = input.pattern.ObjectPoints();
  int expected = 0, detected = 0;
  double worst_px = 0, ss = 0;
  int n = 0;
  for (std::size_t i = 0; i < input.stations.size(); ++i) {
    const HandEyeStationInput& st = input.stations[i];
    const bool sees = he.probe_sees_pattern[i];
    expected += sees;
    if (st.probe_px.empty()) {
      EXPECT_FALSE(sees) << "station " << st.index << " not detected: " << st.problem;
      EXPECT_EQ(st.problem.rfind("station " + std::to_string(st.index) + ": ", 0), 0u) << st.problem;
      EXPECT_NE(st.problem.find(st.image_file), std::string::npos) << st.problem;
      EXPECT_EQ(st.problem.find('\n'), std::string::npos) << st.problem;
      continue;
    }
    ++detected;
    EXPECT_EQ(st.probe_px.size(), object.size()) << "station " << st.index;
    EXPECT_EQ(st.probe_sigma_px, calib::SessionInputOptions{}.default_sigma_px);
    const Rigid3d T_cam_pattern = he.stations[i].T_world_probe.Inverse() * he.T_world_pattern;
    double station_worst = 0;
    for (std::size_t k = 0; k < st.probe_px.size(); ++k) {
      const std::optional<Eigen::Vector2d> uv =
          Project(probe->intrinsics, T_cam_pattern * object[static_cast<std::size_t>(st.point_ids[k])]);
      ASSERT_TRUE(uv.has_value());
      const double e = (st.probe_px[k] - *uv).norm();
      station_worst = std::max(station_worst, e);
      ss += e * e;
      n += 2;
    }
    worst_px = std::max(worst_px, station_worst);
    std::printf("station %d: detected (%s), worst point error %.3f px\n", st.index,
                PatternDetectionMethodName(st.method), station_worst);
  }
  const double rms_px = n > 0 ? std::sqrt(ss / n) : 0.0;
  std::printf("images level: %d of %zu stations detected (truth: %d see the whole board); detection error RMS %.3f "
              "px per coordinate, worst %.3f px\n",
              detected, input.stations.size(), expected, rms_px, worst_px);
  EXPECT_GE(detected, expected);
  // The assumed σ (0.5 px per coordinate) must cover the detections' real error for the covariance to hold. The
  // detected circle centroids are biased by the fisheye view (0.205 px RMS, 0.527 px worst against the truth's
  // projection, enough to put T_rig_cam 0.84 mm off with χ²(6) 58.6); the centroid correction leaves 0.007 px RMS
  // (0.025 px worst): 0.05 px is far below the bias and 7× above what the correction leaves.
  EXPECT_LT(rms_px, calib::SessionInputOptions{}.default_sigma_px);
  EXPECT_LT(rms_px, 0.05);

  const auto t1 = std::chrono::steady_clock::now();
  const HandEyeResult result = SolveHandEye(input, {});
  std::printf("reading (with detection) %.2f s, solving %.2f s\n", read_s,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
  const Eigen::Matrix<double, 6, 1> error = PoseError(result.T_rig_cam, s.truth.T_rig_cam);
  const double chi2 = error.dot(result.covariance.ldlt().solve(error));
  const double mm = error.tail<3>().norm() * 1e3;
  const double deg = error.head<3>().norm() * kRadToDeg;
  const Eigen::Matrix<double, 6, 1> sigma = result.PoseSigma();
  std::printf("hand-eye, images level, true witnesses: %d stations; error %.4f mm, %.5f deg; σ %.4f mm, %.5f deg; "
              "χ²(6) %.2f; RMS probe %.3f px, markers %.3f px\n",
              result.usable_stations, mm, deg, sigma.tail<3>().norm() * 1e3, sigma.head<3>().norm() * kRadToDeg,
              chi2, result.rms_probe_px, result.rms_witness_markers_px);
  EXPECT_EQ(result.usable_stations, detected);
  EXPECT_LT(mm, 1.0);
  EXPECT_LT(deg, 0.05);
  EXPECT_LT(chi2, kChi2Six9999);
  EXPECT_TRUE(result.covariance.allFinite());
  EXPECT_EQ(HandEyeToYaml(result).find("nan"), std::string::npos);
  std::filesystem::remove_all(s.dir);
}

TEST(HandEye, SessionWithoutThePhaseIsAOneLineError) {
  sim::Scenario scenario = sim::LoadScenario(lightcap::testing::SourceDir() / "sim" / "scenarios" / "default.yaml");
  scenario.hand_eye.reset();
  scenario.probing.reset();
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  sim::SimulationOptions options;
  options.replace_existing = true;
  sim::WriteSession(scenario, options, dir);
  const session::SessionPaths paths(dir);
  const Studio studio = session::ReadSessionStudio(paths);
  std::vector<reg::WitnessCamera> cams;
  const session::Truth truth = session::ReadTruth(paths.TruthYaml());
  for (const StudioCamera* sc : studio.CamerasWithRole(CameraRole::kWitness)) {
    reg::WitnessCamera w;
    w.id = sc->id;
    w.unit_id = sc->unit_id;
    w.intrinsics = truth.FindCamera(sc->id)->intrinsics;
    w.T_world_cam = *truth.FindCamera(sc->id)->T_world_cam;
    cams.push_back(w);
  }
  const std::string error = lightcap::testing::ErrorOf([&] { ReadHandEyeInput(paths, studio, cams, {}); });
  EXPECT_EQ(error, paths.LogDir().string() +
                       ": no hand-eye phase (PHASE_HAND_EYE) in the session log: record one (docs/registration.md "
                       "\"Hand-eye session data\")");
}

TEST(HandEye, NoUsableStationNamesEveryStation) {
  SimSession s = MakeSimSession(1, 0.3, "he-unusable");
  HandEyeInput input = ReadHandEyeInput(session::SessionPaths(s.dir), s.studio, s.true_cams, {});
  ASSERT_EQ(input.stations.size(), 8u);
  for (HandEyeStationInput& st : input.stations) {
    st.probe_px.resize(3);
    st.point_ids.resize(3);
  }
  input.stations[5].markers.clear();
  const std::string error = lightcap::testing::ErrorOf([&] { SolveHandEye(input, {}); });
  EXPECT_EQ(error.rfind("no usable hand-eye station: station 0: the probe saw 3 pattern points (need 6); ", 0), 0u)
      << error;
  EXPECT_NE(error.find("; station 5: "), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos);
  input.witness_pattern.clear();
  EXPECT_EQ(lightcap::testing::ErrorOf([&] { SolveHandEye(input, {}); }),
            "the pattern is not seen by the witness cameras");
  std::filesystem::remove_all(s.dir);
}

}  // namespace
}  // namespace lightcap::host
