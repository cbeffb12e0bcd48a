// Runs a scenario's generators: the true studio (cameras, pattern views, probe path, lamps) on the simulated
// clock, with visibility and the problems a studio planner should hear about.
//
//   const Scenario scenario = LoadScenario("sim/scenarios/default.yaml");
//   const GeneratedStudio g = GenerateStudio(scenario);
//   for (const std::string& w : g.warnings) std::cerr << "warning: " << w << "\n";
//   g.truth.views[0].T_world_pattern;  // identity: the floor view defines the world (DESIGN §3)
//
// Deterministic: the same scenario gives the same truth, bit for bit. Generated view and probe layouts draw from
// their own seeds (ViewGenerator::seed, ProbePathGenerator::seed); Scenario::seed only drives noise (clock offsets,
// the nominal T_rig_cam error, and later the measurements), so a new --seed keeps the geometry.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/session/truth.h"
#include "common/studio/studio.h"
#include "sim/scenario.h"

namespace lightcap::sim {

// The simulated clock (host clock = true clock, ns). Witness frames are taken at start_ns + n·frame_period_ns
// (n = the unit's frame_index); calibration views fall on frames, probe windows need not.
struct Timeline {
  int64_t start_ns = 0;
  int64_t frame_period_ns = 0;       // round(1e9 / fps)
  int64_t calibration_begin_ns = 0;  // PHASE_CALIBRATION begin, frame ≥ 0.5 s after the start
  std::vector<int64_t> view_frames;  // frame index of each view
  int64_t calibration_end_ns = 0;    // one view interval after the last view
  int64_t probing_begin_ns = 0;      // 1 s after the calibration ends = the first window's begin
  int64_t probing_end_ns = 0;        // 0.5 s after the last window's end (= probing_begin_ns without probes)
  // Hand-eye phase (scenarios with hand_eye): begins 1 s after the probing (or, without probing, the calibration)
  // ends = the first station window's begin; ends 0.5 s after the last station window's end.
  int64_t hand_eye_begin_ns = 0;
  int64_t hand_eye_end_ns = 0;
  int64_t end_ns = 0;  // the last event of the session

  int64_t FrameTime(int64_t frame) const { return start_ns + frame * frame_period_ns; }
};

Timeline MakeTimeline(const Scenario& scenario, int num_views, int num_probes, int num_stations = 0);

struct GeneratedStudio {
  session::Truth truth;
  Timeline timeline;
  // One line each: a camera that sees few or no views or not the floor view, a capture whose rig few witnesses
  // see, a lamp fewer than 2 probes see, a generated view that no draw could make visible to enough cameras,
  // a hand-eye pattern no witness sees, a hand-eye station the probe or the witnesses cannot use.
  std::vector<std::string> warnings;
};

// Truth camera order: the witness_ring's cameras, then studio.cameras in file order. Throws InputError only
// for a scenario that fails its own checks (ParseScenario already ran them).
GeneratedStudio GenerateStudio(const Scenario& scenario);

// The studio as the host knows it before calibration (the session's studio.yaml, docs/formats.md): ids, roles,
// models, image sizes, unit ids; the probe camera's params; pattern; rig with the nominal T_rig_cam (true
// T_rig_cam with the scenario's fixed rig_nominal_error, then the noise T_rig_cam error drawn from
// Scenario::seed, and its σ when non-zero); α when scenario.radiometric_alpha_known. Passes FindStudioProblem.
Studio HostStudio(const Scenario& scenario, const session::Truth& truth);

// The pose of a camera at `position` looking at `look_at` (camera z towards it), image x horizontal (roll 0),
// image y pointing down, then rolled by roll_rad about the optical axis. look_at must not be straight above or
// below position.
Rigid3d LookAtPose(const Eigen::Vector3d& position, const Eigen::Vector3d& look_at, double roll_rad = 0.0);

}  // namespace lightcap::sim
