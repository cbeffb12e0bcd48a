// The host's ingest core: every message from the edge units decoded, authenticated, deduplicated, recorded to the
// session log before it counts as received, and the per-unit state the status shows (docs/serve.md).
//
//   Ingest ingest(studio, &log_writer);           // log_writer: the session's log/features.lclog
//   ingest.Resume(reader);                        // after a restart: the watermarks from what the log holds
//   const IngestResult r = ingest.OnMessage(bytes, size, zap_user_id, RealtimeNowNs());
//   for (const ReceiptDue& d : ingest.TakeReceipts(now, periodic)) ...   // the server sends them
//
// No sockets here (host/serve/server.h owns them), so the delivery rules of docs/wire.md "Delivery" are tested and
// benchmarked without a network. Nothing throws on bad input: a message that does not decode, or whose unit the
// CURVE key does not allow, is counted under its reason and dropped. A failing log write throws InputError (the
// host cannot keep its promise and must stop).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "common/session/session_log.h"
#include "common/studio/studio.h"
#include "common/wire/envelope.h"
#include "proto/lightcap/v1/session.pb.h"

namespace lightcap::serve {

// Settled sequences of one unit run (docs/wire.md "Delivery", host rules 1-2): `through` and the settled
// intervals above it. Abandoned ranges are intervals too, so a hostile range costs O(log n), not its length.
class Watermark {
 public:
  // Settles one sequence; false when it was settled already (a duplicate).
  bool Settle(uint64_t sequence);
  // Settles [first, last] (abandoned by the unit); returns how many of them were not settled yet.
  uint64_t SettleRange(uint64_t first, uint64_t last);
  bool IsSettled(uint64_t sequence) const;
  uint64_t through() const { return through_; }
  // The highest sequence settled (≥ through).
  uint64_t highest() const { return above_.empty() ? through_ : above_.rbegin()->second; }
  // Sequences below highest() not settled: messages the host is still waiting for.
  uint64_t missing() const;

 private:
  void Advance();
  uint64_t through_ = 0;
  std::map<uint64_t, uint64_t> above_;  // first → last, disjoint, non-adjacent, all > through_ + 1
};

// What the host knows of one unit (its latest run), for the status (docs/serve.md "Status").
struct UnitStatus {
  std::string unit_id;
  uint64_t boot_id = 0;
  std::string camera_id, hostname, software_version, source_kind, architecture;
  int image_width = 0, image_height = 0;
  double nominal_fps = 0.0;
  bool known_to_studio = false;  // the studio description has a camera with this unit_id
  // Counters over all runs of the unit.
  uint64_t recorded = 0;        // messages appended to the log
  uint64_t feature_frames = 0;  // FeatureFrames among them
  uint64_t duplicates = 0;
  uint64_t reordered = 0;       // arrived with a sequence below the run's highest (resends after a reconnect)
  uint64_t hellos = 0;          // completed handshakes seen (connects and reconnects)
  uint64_t restarts = 0;        // new boot ids after the first
  uint64_t abandoned_lost = 0;  // sequences the unit abandoned and the host never received
  // The latest run.
  uint64_t through = 0, highest = 0, missing = 0;
  int64_t first_seen_ns = 0, last_seen_ns = 0;  // host clock
  double fps = 0.0;                             // FeatureFrames per second over the last ~2 s (host clock)
  // unit clock − host clock, from the largest (send − arrival) of the last ~5 s: that is the offset minus the
  // smallest latency, a lower bound within the network's best latency (loopback/LAN: well below 1 ms).
  std::optional<double> clock_offset_ms;
  double latency_ms_max = 0.0;  // arrival − send over the last period (clock offset removed)
  // Last restart: the time between the old run's last message and the new run's first (host clock), s.
  std::optional<double> last_restart_gap_s;
  uint64_t last_restart_unsettled = 0;  // sequences of the old run never settled
  double connected_after_s = 0.0;       // the latest hello's uptime_s: its run's time from start to connected
  std::optional<v1::UnitStats> stats;  // the latest heartbeat's
  v1::Mode mode = v1::MODE_UNSPECIFIED;
  std::string routing_id;  // for replies (ZeroMQ ROUTER identity)
};

enum class IngestOutcome {
  kRecorded,      // new: appended to the log
  kDuplicate,     // settled already: counted, not recorded
  kMalformed,     // did not decode (counted under its DecodeStatus)
  kUnauthorized,  // the CURVE key may not speak for header.unit_id
};

struct IngestResult {
  IngestOutcome outcome = IngestOutcome::kMalformed;
  wire::DecodeStatus status = wire::DecodeStatus::kOk;
  const v1::Envelope* envelope = nullptr;  // valid until the next OnMessage (kRecorded / kDuplicate)
};

struct ReceiptDue {
  std::string unit_id, routing_id;
  uint64_t boot_id = 0, through = 0;
};

// A command acknowledgement as received.
struct AckSeen {
  uint64_t boot_id = 0, sequence = 0;
  bool ok = false;
  std::string error;
};

class Ingest {
 public:
  // `log` may be null (benchmarks of the decision path only). `require_keys`: every message must come through a
  // CURVE key that the studio lists for its unit (ZAP user id = the Z85 public key).
  Ingest(const Studio& studio, session::SessionLogWriter* log, bool require_keys);

  // Rebuilds every run's watermark and the unit table from records already in the log (a restarted host);
  // returns the number of envelope records applied.
  uint64_t Resume(session::SessionLogReader& reader);
  // The phase the resumed log leaves running (PHASE_UNSPECIFIED when none).
  v1::Phase resumed_phase() const { return resumed_phase_; }
  // Where recorded messages go from now on (null: nowhere).
  void SetLog(session::SessionLogWriter* log) { log_ = log; }

  // One message as received: bytes, the ZAP user id ("" without CURVE), the ROUTER routing id, host time.
  IngestResult OnMessage(const void* data, size_t size, std::string_view user_id, std::string_view routing_id,
                         int64_t now_ns);

  // Writes every message recorded since the last call to the log (one write(2)). Call before sending receipts,
  // before reading watermarks for a phase end, and before anything else is appended.
  void Flush();

  // Appends a host record (phase, probe capture) to the log, stamped now (after the staged messages).
  void RecordHostEvent(v1::SessionRecord record, int64_t now_ns);

  // Receipts to send now: after a hello at once, and (periodic) for every run whose `through` advanced since
  // its last receipt.
  std::vector<ReceiptDue> TakeReceipts(bool periodic);

  // Called once per status period: updates fps, clock offsets, latencies.
  void UpdateRates(int64_t now_ns);

  const std::map<std::string, UnitStatus>& units() const { return units_; }
  UnitStatus* FindUnit(const std::string& unit_id);
  const wire::WireCounters& wire_counters() const { return counters_; }
  uint64_t unauthorized() const { return unauthorized_; }
  uint64_t recorded() const { return recorded_; }
  uint64_t duplicates() const { return duplicates_; }
  // The acks of command `command_id`, by unit.
  const std::map<std::string, AckSeen>* AcksOf(uint64_t command_id) const;
  // Watermark of a unit's current run (nullptr when unknown).
  const Watermark* RunWatermark(const std::string& unit_id) const;
  // Unit ids allowed for a Z85 key (from the studio); empty set for an unknown key.
  const std::set<std::string>& UnitsOfKey(std::string_view z85) const;
  bool KeyKnown(std::string_view z85) const { return units_of_key_.find(z85) != units_of_key_.end(); }

 private:
  struct RateWindow {
    std::deque<int64_t> frame_times;                  // host ns of recent FeatureFrames
    std::deque<std::pair<int64_t, int64_t>> offsets;  // (host ns, send − arrival ns)
  };
  struct Run {
    Watermark watermark;
    uint64_t receipted = 0;
    bool receipt_due = false;
    std::string routing_id;
    // The run's unit, cached at the run's first message (std::map nodes are stable): one map lookup per message.
    UnitStatus* unit = nullptr;
    RateWindow* rates = nullptr;
  };
  // The run of a header's (unit, boot), created on its first message (second: true when new).
  std::pair<Run*, bool> RunOf(const v1::Header& h, int64_t host_ns);
  // Applies a decoded envelope to its run's state; false for a duplicate.
  bool Apply(const v1::Envelope& e, int64_t host_ns, std::string_view routing_id, Run& run, bool new_run);
  void AppendEnvelopeRecord(const void* data, size_t size, int64_t now_ns);

  session::SessionLogWriter* log_;
  bool require_keys_;
  std::map<std::string, std::set<std::string>, std::less<>> units_of_key_;
  std::set<std::string> studio_units_;
  std::map<std::string, std::string> camera_of_unit_;
  std::map<std::pair<std::string, uint64_t>, Run> runs_;
  std::map<std::string, UnitStatus> units_;
  std::map<std::string, RateWindow> rates_;
  std::map<uint64_t, std::map<std::string, AckSeen>> acks_;
  wire::WireCounters counters_;
  uint64_t unauthorized_ = 0, recorded_ = 0, duplicates_ = 0;
  v1::Envelope envelope_;
  std::string record_bytes_;
  int64_t last_host_ns_ = 0;
  v1::Phase resumed_phase_ = v1::PHASE_UNSPECIFIED;
};

}  // namespace lightcap::serve
