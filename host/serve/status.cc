// Status of the live host (docs/serve.md "Status").
#include "host/serve/status.h"

#include <cinttypes>
#include <cstdio>

#include "common/wire/envelope.h"

namespace lightcap::serve {
namespace {

// A unit is live when it spoke in the last 3 s (heartbeats come every second).
constexpr int64_t kLiveNs = 3'000'000'000;

const char* ModeName(v1::Mode m) {
  switch (m) {
    case v1::MODE_IDLE: return "idle";
    case v1::MODE_CALIBRATION: return "calibration";
    case v1::MODE_TRACKING: return "tracking";
    default: return "unknown";
  }
}

// One unit of status.json ("units"): the fields docs/serve.md "Status" lists.
nlohmann::json UnitJson(const UnitStatus& u, int64_t now_ns) {
  nlohmann::json x;
  x["unit_id"] = u.unit_id;
  x["camera_id"] = u.camera_id;
  x["known_to_studio"] = u.known_to_studio;
  x["boot_id"] = u.boot_id;
  x["hostname"] = u.hostname;
  x["software_version"] = u.software_version;
  x["source_kind"] = u.source_kind;
  x["mode"] = ModeName(u.mode);
  x["live"] = now_ns - u.last_seen_ns < kLiveNs;
  x["last_seen_s_ago"] = static_cast<double>(now_ns - u.last_seen_ns) * 1e-9;
  x["fps"] = u.fps;
  x["nominal_fps"] = u.nominal_fps;
  x["recorded"] = u.recorded;
  x["feature_frames"] = u.feature_frames;
  x["duplicates"] = u.duplicates;
  x["reordered"] = u.reordered;
  x["through"] = u.through;
  x["highest"] = u.highest;
  x["missing"] = u.missing;
  x["abandoned_lost"] = u.abandoned_lost;
  x["hellos"] = u.hellos;
  x["restarts"] = u.restarts;
  if (u.last_restart_gap_s) {
    x["last_restart_gap_s"] = *u.last_restart_gap_s;
    x["last_restart_unsettled"] = u.last_restart_unsettled;
  }
  if (u.clock_offset_ms) x["clock_offset_ms"] = *u.clock_offset_ms;
  x["latency_spread_ms"] = u.latency_ms_max;
  x["connected_after_s"] = u.connected_after_s;
  if (u.stats) {
    x["unit_messages_dropped"] = u.stats->messages_dropped();
    x["unit_messages_unconfirmed"] = u.stats->messages_unconfirmed();
    x["unit_frames_dropped"] = u.stats->frames_dropped();
    x["unit_send_queue_depth"] = u.stats->send_queue_depth();
    x["unit_reconnects"] = u.stats->reconnects();
    if (u.stats->has_temperature()) x["temperature_c"] = u.stats->temperature_c();
  }
  return x;
}

}  // namespace

nlohmann::json StatusJson(const Ingest& ingest, const ServeCounters& c, const std::vector<CaptureMark>& captures) {
  nlohmann::json j;
  j["format"] = "lightcap.status/1";
  j["time_ns"] = c.now_ns;
  j["uptime_s"] = static_cast<double>(c.now_ns - c.started_ns) * 1e-9;
  j["phase"] = c.phase;
  j["data_endpoint"] = c.data_endpoint;
  j["control_endpoint"] = c.control_endpoint;
  j["recorded"] = ingest.recorded();
  j["duplicates"] = ingest.duplicates();
  j["malformed"] = ingest.wire_counters().dropped();
  j["malformed_by_reason"] = nlohmann::json::object();
  for (size_t s = 1; s < static_cast<size_t>(wire::DecodeStatus::kCount); ++s) {
    const uint64_t n = ingest.wire_counters().by_status[s];
    if (n != 0) j["malformed_by_reason"][wire::DecodeStatusName(static_cast<wire::DecodeStatus>(s))] = n;
  }
  j["unauthorized"] = ingest.unauthorized();
  j["zap_refused"] = c.zap_refused;
  j["messages_per_s"] = c.messages_per_s;
  j["commands_sent"] = c.commands_sent;
  j["receipts_sent"] = c.receipts_sent;
  nlohmann::json units = nlohmann::json::array();
  uint64_t missing = 0;
  int live = 0;
  for (const auto& [id, u] : ingest.units()) {
    nlohmann::json x = UnitJson(u, c.now_ns);
    live += x["live"].get<bool>() ? 1 : 0;
    missing += u.missing;
    units.push_back(std::move(x));
  }
  j["units"] = std::move(units);
  j["units_live"] = live;
  j["missing"] = missing;
  nlohmann::json caps = nlohmann::json::array();
  for (const CaptureMark& m : captures) {
    nlohmann::json x;
    x["probe_index"] = m.probe_index;
    x["purpose"] = m.purpose;
    x["capture_timestamp_ns"] = m.capture_timestamp_ns;
    x["evaluated"] = m.evaluated;
    nlohmann::json by_unit = nlohmann::json::object();
    for (const auto& [unit, n] : m.frames_by_unit) by_unit[unit] = n;
    x["rig_frames_by_unit"] = std::move(by_unit);
    x["clock_offset_spread_ms"] = m.clock_offset_spread_ms;
    x["verdict"] = m.verdict;
    caps.push_back(std::move(x));
  }
  j["captures"] = std::move(caps);
  j["units_expected"] = c.units_expected;
  j["units_missing"] = c.units_missing;
  nlohmann::json late = nlohmann::json::array();
  for (const LateJoin& l : c.late_joins) late.push_back({{"unit_id", l.unit_id}, {"phase", l.phase}, {"after_s", l.after_s}});
  j["late_joins"] = std::move(late);
  return j;
}

std::string StatusLine(const nlohmann::json& s) {
  char line[512];
  std::snprintf(line, sizeof line,
                "serve: %zu units (%d live), %.0f msg/s, recorded %" PRIu64 ", dup %" PRIu64 ", malformed %" PRIu64
                ", refused %" PRIu64 ", missing %" PRIu64 ", captures %zu, phase %s",
                s["units"].size(), s["units_live"].get<int>(), s["messages_per_s"].get<double>(),
                s["recorded"].get<uint64_t>(), s["duplicates"].get<uint64_t>(), s["malformed"].get<uint64_t>(),
                s["zap_refused"].get<uint64_t>() + s["unauthorized"].get<uint64_t>(), s["missing"].get<uint64_t>(),
                s["captures"].size(), s["phase"].get<std::string>().c_str());
  std::string text = line;
  const nlohmann::json missing = s.value("units_missing", nlohmann::json::array());
  if (!missing.empty()) {
    text += "; not connected:";
    for (size_t i = 0; i < missing.size(); ++i) text += (i ? ", " : " ") + missing[i].get<std::string>();
    text += " (" + std::to_string(missing.size()) + " of " +
            std::to_string(s.value("units_expected", nlohmann::json::array()).size()) + " expected)";
  }
  return text;
}

std::string StatusTable(const nlohmann::json& s) {
  std::string out = StatusLine(s) + "\n";
  char row[512];
  std::snprintf(row, sizeof row, "%-14s %-12s %-11s %6s %9s %7s %5s %6s %4s %6s %9s %7s\n", "unit", "camera", "mode",
                "fps", "recorded", "missing", "dup", "reord", "rst", "drops", "offset_ms", "seen_s");
  out += row;
  for (const nlohmann::json& u : s["units"]) {
    char offset[32] = "-";
    if (u.contains("clock_offset_ms")) std::snprintf(offset, sizeof offset, "%.2f", u["clock_offset_ms"].get<double>());
    std::snprintf(row, sizeof row, "%-14s %-12s %-11s %6.1f %9" PRIu64 " %7" PRIu64 " %5" PRIu64 " %6" PRIu64
                  " %4" PRIu64 " %6" PRIu64 " %9s %7.1f\n",
                  u["unit_id"].get<std::string>().c_str(), u["camera_id"].get<std::string>().c_str(),
                  u["mode"].get<std::string>().c_str(), u["fps"].get<double>(), u["recorded"].get<uint64_t>(),
                  u["missing"].get<uint64_t>(), u["duplicates"].get<uint64_t>(), u["reordered"].get<uint64_t>(),
                  u["restarts"].get<uint64_t>(), u.value("unit_messages_dropped", uint64_t{0}), offset,
                  u["last_seen_s_ago"].get<double>());
    out += row;
  }
  for (const nlohmann::json& l : s.value("late_joins", nlohmann::json::array())) {
    char late[256];
    std::snprintf(late, sizeof late, "  unit %s joined phase %s %.1f s after it began\n",
                  l["unit_id"].get<std::string>().c_str(), l["phase"].get<std::string>().c_str(),
                  l["after_s"].get<double>());
    out += late;
  }
  for (const nlohmann::json& c : s["captures"]) {
    if (c["evaluated"].get<bool>()) out += "  " + c["verdict"].get<std::string>() + "\n";
  }
  return out;
}

}  // namespace lightcap::serve
