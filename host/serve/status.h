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

// An expected unit that connected after the running phase began (it missed what the phase showed until then).
struct LateJoin {
  std::string unit_id, phase;
  double after_s = 0.0;  // host time from the phase's begin to the unit's hello
};

struct ServeCounters {
  uint64_t zap_refused = 0;       // CURVE clients whose key is not in the allow-list
  uint64_t commands_sent = 0;
  uint64_t receipts_sent = 0;
  double messages_per_s = 0.0;    // recorded messages, last status period
  std::string phase;              // "none", "calibration", …
  std::string data_endpoint, control_endpoint;
  int64_t started_ns = 0, now_ns = 0;
  std::vector<std::string> units_expected;  // the studio's units
  std::vector<std::string> units_missing;   // of them, not connected now
  std::vector<LateJoin> late_joins;
};

nlohmann::json StatusJson(const Ingest& ingest, const ServeCounters& counters,
                          const std::vector<CaptureMark>& captures);
// "serve: 7 units (7 live), 212 msg/s, recorded 10234, dup 3, malformed 0, refused 0, missing 0, phase probing",
// then "; not connected: edge-w3, edge-w7 (2 of 17 expected)" while expected units are missing.
std::string StatusLine(const nlohmann::json& status);
// One row per unit: unit, camera, fps, recorded, missing, dup, reordered, restarts, drops, offset, last seen.
std::string StatusTable(const nlohmann::json& status);

}  // namespace lightcap::serve
