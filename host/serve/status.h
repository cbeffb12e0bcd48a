// The live status of `lightcap serve`: SESSION/status.json (docs/serve.md "Status"), the one-line summary on
// stderr and the per-unit table `lightcap ctl SESSION status` prints.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/serve/ingest.h"

namespace lightcap::serve {

// A probe capture marked in the live session and the witness observations of the rig around it.
struct CaptureMark {
  uint32_t probe_index = 0;
  std::string purpose;  // "lights" / "hand_eye"
  int64_t capture_timestamp_ns = 0;
  int64_t marked_host_ns = 0;
  bool evaluated = false;
  // Per unit: FeatureFrames with markers whose capture time is within ±window/2 of the capture.
  std::vector<std::pair<std::string, int>> frames_by_unit;
  double clock_offset_spread_ms = 0.0;  // largest − smallest unit clock offset at evaluation
  std::string verdict;                  // one line
};

struct ServeCounters {
  uint64_t zap_refused = 0;       // CURVE clients whose key is not in the allow-list
  uint64_t commands_sent = 0;
  uint64_t receipts_sent = 0;
  double messages_per_s = 0.0;    // recorded messages, last status period
  std::string phase;              // "none", "calibration", …
  std::string data_endpoint, control_endpoint;
  int64_t started_ns = 0, now_ns = 0;
};

nlohmann::json StatusJson(const Ingest& ingest, const ServeCounters& counters,
                          const std::vector<CaptureMark>& captures);
// "serve: 7 units (7 live), 212 msg/s, recorded 10234, dup 3, malformed 0, refused 0, missing 0, phase probing".
std::string StatusLine(const nlohmann::json& status);
// One row per unit: unit, camera, fps, recorded, missing, dup, reordered, restarts, drops, offset, last seen.
std::string StatusTable(const nlohmann::json& status);

}  // namespace lightcap::serve
