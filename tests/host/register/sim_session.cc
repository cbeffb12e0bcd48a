// Test support of host/register: simulated sessions.
#include "tests/host/register/sim_session.h"

#include <unistd.h>

#include <cmath>

#include "common/geometry/rotation.h"
#include "host/calib/calibration_report.h"
#include "host/calib/calibrator.h"
#include "host/calib/session_input.h"
#include "sim/scenario.h"
#include "sim/session_writer.h"
#include "tests/testing/test_support.h"

namespace lightcap::reg::testing {

SimSession MakeSimSession(uint64_t seed, double marker_px, const std::string& name) {
  return MakeSimSession(seed, marker_px, name, session::SimulationLevel::kFeatures, {});
}

SimSession MakeSimSession(uint64_t seed, double marker_px, const std::string& name, session::SimulationLevel level,
                          const std::function<void(sim::Scenario*)>& edit) {
  sim::Scenario scenario = sim::LoadScenario(lightcap::testing::SourceDir() / "sim" / "scenarios" / "default.yaml");
  scenario.seed = seed;  // the noise only: cameras, views and the probe path stay (sim/scenario.h)
  scenario.noise.marker_px = marker_px;
  if (edit) edit(&scenario);
  SimSession s;
  s.dir = std::filesystem::temp_directory_path() / ("lightcap-register-" + name + "-" + std::to_string(::getpid()));
  sim::SimulationOptions options;
  options.replace_existing = true;
  options.level = level;
  sim::WriteSession(scenario, options, s.dir);
  const session::SessionPaths paths(s.dir);
  s.truth = session::ReadTruth(paths.TruthYaml());
  s.studio = session::ReadSessionStudio(paths);
  for (const StudioCamera* sc : s.studio.CamerasWithRole(CameraRole::kWitness)) {
    const session::TruthCamera* t = s.truth.FindCamera(sc->id);
    WitnessCamera w;
    w.id = sc->id;
    w.unit_id = sc->unit_id;
    w.intrinsics = t->intrinsics;
    w.T_world_cam = *t->T_world_cam;
    s.true_cams.push_back(w);
  }
  s.log = MarkerLog(paths, s.true_cams);
  s.captures = session::ReadProbeCaptures(paths.CapturesYaml());
  return s;
}

std::vector<WitnessCamera> CalibrateWitnesses(const SimSession& s, std::string* problem) {
  const session::SessionPaths paths(s.dir);
  calib::SessionInputOptions input;
  input.floor_view = 0;
  calib::SessionInputReport report;
  const calib::CalibrationData data = calib::ReadSessionObservations(paths, s.studio, input, &report);
  const calib::CalibrationResult calibration = calib::Calibrate(data);
  problem->clear();
  if (!calibration.usable) {
    *problem = calibration.problem;
    return {};
  }
  calib::WriteCalibrationOutputs(data, calibration, paths.OutDir());
  return LoadWitnessCameras(paths.OutDir() / "calibration.yaml", s.studio);
}

Eigen::Matrix<double, 6, 1> PoseError(const Rigid3d& estimate, const Rigid3d& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = QuaternionToAngleAxis(estimate.rotation.conjugate() * truth.rotation);
  e.tail<3>() = truth.translation - estimate.translation;
  return e;
}

void Chi2Band(double dof, double z, double* lo, double* hi) {
  const double a = 2.0 / (9.0 * dof);
  *lo = dof * std::pow(1 - a - z * std::sqrt(a), 3);
  *hi = dof * std::pow(1 - a + z * std::sqrt(a), 3);
}

}  // namespace lightcap::reg::testing
