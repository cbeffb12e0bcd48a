// The features level of the simulator: what the witness units stream (session-log records) and the blobs the
// probe images hold, from a generated studio plus the scenario's noise.
//
//   const GeneratedStudio g = GenerateStudio(scenario);
//   const SimulatedFeatures f = SimulateFeatures(scenario, g, session::SimulationLevel::kFeatures);
//   f.records;  // SessionRecords in log order (host_timestamp_ns non-decreasing)
//   f.blobs;    // probes/blobs.yaml content (features level)
//
// Log content and timing: docs/formats.md "The session log" and "Scenario file". Every unit's messages carry
// sequence 1, 2, … in capture order (a message lost to noise.message_loss leaves its number out), capture
// timestamps on the unit's clock (true time + clock offset), host timestamps = true capture time + 2 ms.
// Noise streams are per unit / per probe and lamp (sim/streams.h), keyed on Scenario::seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/session/handeye_files.h"
#include "common/session/probe_files.h"
#include "common/session/session_folder.h"
#include "proto/lightcap/v1/session.pb.h"
#include "sim/scenario.h"
#include "sim/studio_generator.h"

namespace lightcap::sim {

// Time from a frame's capture to its arrival at the host (ns).
inline constexpr int64_t kSimulatedLatencyNs = 2000000;

struct SimulatedFeatures {
  std::vector<v1::SessionRecord> records;
  // Features level only (empty at images level, where the host detects the blobs in the images).
  session::ProbeBlobs blobs;
  // Features level with a hand-eye phase: the probe camera's pattern points per station that sees the pattern
  // (handeye/pattern_points.yaml).
  session::HandEyePoints handeye_points;
  // Per probe, the lamp id of each blob in `blobs` (truth's blob_lamps).
  std::vector<std::vector<std::string>> blob_lamps;
  uint64_t feature_frames = 0;
  uint64_t moving_frames = 0;  // probing frames taken while the rig moved
  uint64_t pattern_detections = 0;
  uint64_t marker_detections = 0;
  uint64_t lost_messages = 0;
};

// image_files: per probe, the files of its ProbeCaptureEvent (relative to the session folder; empty at features
// level) and exposure_times_s (one per file, or empty for a ready HDR file). May be empty (= no files).
struct ProbeCaptureFiles {
  std::vector<std::string> image_files;
  std::vector<double> exposure_times_s;
};

SimulatedFeatures SimulateFeatures(const Scenario& scenario, const GeneratedStudio& generated,
                                   session::SimulationLevel level,
                                   const std::vector<ProbeCaptureFiles>& capture_files = {});

// The rig pose at true time t_ns over the probing phase: stationary inside capture i's window, smoothly interpolated
// (smoothstep in time, slerp/lerp in pose) between consecutive windows. *moving says which. Clamped outside [first,
// last].
Rigid3d RigPoseAt(const session::Truth& truth, int64_t t_ns, bool* moving);
// The same over any still windows in time order (truth.probes, or the hand-eye stations).
Rigid3d RigPoseAt(const std::vector<session::TruthProbe>& stills, int64_t t_ns, bool* moving);

}  // namespace lightcap::sim
