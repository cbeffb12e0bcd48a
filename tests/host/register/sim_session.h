// Test support of host/register: a simulated default-studio session written once per process, read back as
// `lightcap register` reads it, with the true witness cameras and truth.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/session/probe_files.h"
#include "common/session/session_folder.h"
#include "common/session/truth.h"
#include "common/studio/studio.h"
#include "host/register/rig_registration.h"
#include "sim/scenario.h"

namespace lightcap::reg::testing {

struct SimSession {
  std::filesystem::path dir;
  session::Truth truth;
  Studio studio;
  std::vector<WitnessCamera> true_cams;  // from truth.yaml, no σs
  MarkerLog log;
  session::ProbeCaptures captures;
};

// The default scenario at features level with marker noise `marker_px` and noise seed `seed`, in a scratch folder
// named `name` (kept: the caller removes it with std::filesystem::remove_all when done, or keeps it).
SimSession MakeSimSession(uint64_t seed, double marker_px, const std::string& name);
// The same at `level`, the scenario changed by `edit` (if set) before it is written.
SimSession MakeSimSession(uint64_t seed, double marker_px, const std::string& name, session::SimulationLevel level,
                          const std::function<void(sim::Scenario*)>& edit);

// The witnesses as `lightcap calibrate` finds them from the session's calibration phase (floor view 0): calibrates,
// writes out/calibration.yaml (with pose_sigma and intrinsics_sigma) and loads it back. *problem (gtest-friendly,
// empty on success) says why the calibration is unusable; then the result is empty.
std::vector<WitnessCamera> CalibrateWitnesses(const SimSession& s, std::string* problem);

// R_true = R̂·Exp(ω), t_true = t̂ + υ: the error in the covariance's tangent space.
Eigen::Matrix<double, 6, 1> PoseError(const Rigid3d& estimate, const Rigid3d& truth);

// The central two-sided quantile band of χ²(dof) at standard-normal z (Wilson–Hilferty).
void Chi2Band(double dof, double z, double* lo, double* hi);

}  // namespace lightcap::reg::testing
