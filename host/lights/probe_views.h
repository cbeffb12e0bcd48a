// The probe poses light estimation starts from: out/probe_poses.yaml (lightcap.probe_poses/1, written by lightcap
// register, docs/registration.md "Outputs") or a simulated session's truth (development and tests).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/session/truth.h"
#include "host/lights/probe_rays.h"

namespace lightcap::lights {

struct ProbeViewList {
  std::vector<ProbeView> views;      // registered probes only, in file order
  std::vector<std::string> failed;   // "probe 12: <problem>" of every probe with status failed
  std::optional<Rigid3d> T_rig_cam;  // what registration composed the poses with (probe_poses.yaml)
  std::string T_rig_cam_source;      // "hand_eye" | "studio" (empty: the truth)
};

// Strict reader of probe_poses.yaml: unknown keys, a wrong format, a covariance that is not 36 finite numbers
// or not symmetric positive semi-definite are InputErrors "file:line: field: problem". Only what light estimation
// needs is kept (index, status, T_world_cam, covariance).
ProbeViewList ReadProbePosesFile(const std::filesystem::path& path);

// The truth's T_world_probe of every probe, covariance zero.
ProbeViewList ProbeViewsFromTruth(const session::Truth& truth);

}  // namespace lightcap::lights
