// One witness-camera unit at run time: capture thread → bounded frame queue → processing thread → publisher
// (network thread = the caller's), heartbeats with UnitStats, and the control channel (docs/edge.md "Pipeline").
//
//   std::atomic<bool> stop{false};                      // set from a SIGTERM/SIGINT handler
//   UnitResult r = RunUnit(config, keys, std::move(source), std::move(processor), stop);
//   // r.exit_code, r.summary (one line)
//
// Capture never waits for processing: when the frame queue (edge.yaml frame_queue) is full, the oldest waiting
// frame is dropped and counted (frames_dropped); a source that is not live (FrameSource::live: a replay at fps 0,
// the features-level synthetic source) waits for room instead, in the frame queue and before the network thread,
// so it loses no frame. In idle mode frames are captured and counted, not processed.
// Nothing here throws; the source's and the socket's failures end the run with a one-line reason.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "edge/config/edge_config.h"
#include "edge/source/frame.h"
#include "edge/source/frame_source.h"

namespace lightcap::edge {

struct UnitResult {
  int exit_code = 0;    // 0: stopped (signal or end of a finite source); 1: the source or the socket failed
  std::string summary;  // one line: why it stopped and the final counters
};

// Runs the unit until `stop` becomes true, the source ends, or it fails. `source` must not be started yet.
// On the way out: the queued frames are processed, a last heartbeat is sent, and the unit waits up to
// delivery.drain_timeout_s for the host to receipt everything.
[[nodiscard]] UnitResult RunUnit(const EdgeConfig& config, const std::optional<CurveKeys>& keys,
                                 std::unique_ptr<FrameSource> source, std::unique_ptr<FrameProcessor> processor,
                                 const std::atomic<bool>& stop);

// The board temperature in °C from /sys/class/thermal/thermal_zone0/temp (millidegrees), nullopt if unreadable.
std::optional<double> ReadBoardTemperatureC();

}  // namespace lightcap::edge
