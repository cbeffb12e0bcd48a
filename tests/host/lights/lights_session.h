// Test support of host/lights: simulated sessions (features level) written once per process and read back as
// lightcap estimate reads them, with the truth and the estimator's inputs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "common/session/probe_files.h"
#include "common/session/truth.h"
#include "common/studio/studio.h"
#include "host/lights/light_estimator.h"
#include "host/lights/probe_views.h"
#include "sim/scenario.h"

namespace lightcap::lights::testing {

struct LightsSession {
  std::filesystem::path dir;
  session::Truth truth;
  Studio studio;
  CameraIntrinsics probe_camera;
  session::ProbeBlobs blobs;
  std::vector<ProbeView> truth_views;
};

// sim/scenarios/<scenario_file> at features level with noise seed `seed`, edited by `edit` (if set), in a folder
// under the temp dir named `name` and the process id. The caller removes it.
LightsSession MakeLightsSession(const std::string& scenario_file, uint64_t seed, const std::string& name,
                                const std::function<void(sim::Scenario*)>& edit = {});

// A session removed when it goes out of scope (for the once-per-process sessions of the tests).
struct ScopedLightsSession {
  explicit ScopedLightsSession(LightsSession s) : session(std::move(s)) {}
  ~ScopedLightsSession() {
    std::error_code ec;
    std::filesystem::remove_all(session.dir, ec);
  }
  ScopedLightsSession(const ScopedLightsSession&) = delete;
  ScopedLightsSession& operator=(const ScopedLightsSession&) = delete;
  LightsSession session;
};

// The probe poses as lightcap register finds them, with the true witness cameras and the true T_rig_cam (so the
// poses carry the registration's own error and covariance only): registers every capture, writes
// out/probe_poses.yaml and reads it back with ReadProbePosesFile. *failed receives the failed probes' count.
// `nominal_rig_cam`: studio.yaml's T_rig_cam instead (the scenario's rig_nominal_error off the truth), as
// lightcap register uses it when hand-eye is skipped.
// `rig_cam_covariance`: T_rig_cam's covariance registration composes into every pose (ω, υ; default none), as a
// hand_eye.yaml's or studio.yaml's T_rig_cam_sigma.
ProbeViewList RegisteredViews(
    const LightsSession& s, int* failed, bool nominal_rig_cam = false,
    const Eigen::Matrix<double, 6, 6>& rig_cam_covariance = Eigen::Matrix<double, 6, 6>::Zero());

// lights.json (`lights_json`) against the truth, as the acceptance says: one light per lamp, each `ok`,
// within the bars (position 1 cm, direction 0.5°, beam angle 0.5°, relative k2 2 %) and within 4σ of the σs the
// file states (what the noise allows). Each lamp's errors are printed. GoogleTest failures, not exceptions.
void ExpectLightsMatchTruth(const std::filesystem::path& lights_json, const session::Truth& truth);

// The truth lamp of every blob of a probe (blob_lamps), or "" when the truth has no list.
const std::string& BlobLamp(const session::Truth& truth, int probe_index, int blob_index);

}  // namespace lightcap::lights::testing
