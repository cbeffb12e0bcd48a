// lightcap serve: sockets, control, phases, capture marks, status (docs/serve.md); ZAP in common/net/zap.h.
#include "host/serve/server.h"

#include <zmq.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "common/net/curve.h"
#include "common/net/zap.h"
#include "common/session/session_folder.h"
#include "common/studio/studio_yaml.h"
#include "common/wire/envelope.h"
#include "host/serve/control_request.h"
#include "host/serve/ingest.h"
#include "host/serve/status.h"

namespace lightcap::serve {
namespace {

using nlohmann::json;

constexpr int64_t kNsPerS = 1'000'000'000;
constexpr int64_t kCaptureHalfWindowNs = kNsPerS / 2;   // witness frames within ±0.5 s of a capture
constexpr int64_t kCaptureEvaluateAfterNs = 3 * kNsPerS / 2;
constexpr int64_t kRecentFramesNs = 20 * kNsPerS;       // kept for capture evaluation (host clock)
constexpr double kAllowedOffsetSpreadMs = 50.0;         // 10 % of the ±0.5 s window
constexpr int64_t kConnectedNs = 3 * kNsPerS;           // a unit is connected when it spoke in the last 3 s

struct PhaseMode {
  v1::Mode mode;
  uint32_t pattern_every_nth;
};
PhaseMode ModeOfPhase(v1::Phase p) {
  switch (p) {
    case v1::PHASE_CALIBRATION: return {v1::MODE_CALIBRATION, 1};
    case v1::PHASE_HAND_EYE: return {v1::MODE_CALIBRATION, 1};  // markers and the pattern on every frame
    case v1::PHASE_PROBING: return {v1::MODE_TRACKING, 1};
    default: return {v1::MODE_IDLE, 1};
  }
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  return list;
}

class Server {
 public:
  Server(const ServeOptions& o, const std::atomic<bool>& stop) : o_(o), stop_(stop), paths_(o.session_dir) {}
  int Run();

 private:
  void PrepareSession();
  void Bind();
  void ReceiveData(int64_t now);
  void ReceiveBatch(int64_t now);
  void ReceiveControl(int64_t now);
  json HandleControl(const json& request, int64_t now, bool* deferred);
  json HandlePhase(const json& request, int64_t now, bool* deferred);
  json HandleMode(const json& request);
  // Expected units (the studio's) that are not connected now: never said hello, or silent for 3 s.
  std::vector<std::string> MissingUnits(int64_t now) const;
  // Logs the begin record, commands every connected unit, names the expected units that are not there.
  json BeginPhase(v1::Phase phase, int64_t now, int64_t requested_ns);
  // A pending begin: begins once every expected unit is connected, or at its deadline (or `force`).
  void FinishPhaseBegin(int64_t now, bool force);
  // The mode a unit is told at its hello: a ctl mode for it, else one for all units, else the phase's.
  PhaseMode ModeForUnit(const std::string& unit_id) const;
  void OnHello(const UnitStatus& unit, int64_t now);
  // False when the unit is not connected (or its queue is full).
  bool SendCommand(const UnitStatus& unit, v1::Command command);
  void SetModeAll(v1::Phase phase, uint64_t command_id, std::set<std::string>* units);
  void FinishPhaseEnd(int64_t now, bool force);
  void EvaluateCaptures(int64_t now, bool all);
  void SendReceipts(bool periodic);
  void WriteStatus(int64_t now, bool line);
  void Reply(const json& reply);

  const ServeOptions& o_;
  const std::atomic<bool>& stop_;
  session::SessionPaths paths_;
  Studio studio_;
  std::unique_ptr<session::SessionLogWriter> log_;
  std::unique_ptr<Ingest> ingest_;
  void* context_ = nullptr;
  void* router_ = nullptr;
  void* control_ = nullptr;
  std::unique_ptr<net::ZapAuthenticator> zap_;
  ServeCounters counters_;
  uint64_t boot_id_ = wire::NewBootId(), sequence_ = 0;
  uint64_t next_command_id_ = static_cast<uint64_t>(wire::RealtimeNowNs() / 1000);  // unique across restarts
  v1::Phase phase_ = v1::PHASE_UNSPECIFIED;
  struct PendingEnd {
    v1::Phase phase;
    uint64_t command_id;
    std::set<std::string> units;
    int64_t deadline_ns;
  };
  std::optional<PendingEnd> pending_end_;
  struct PendingBegin {
    v1::Phase phase;
    int64_t requested_ns, deadline_ns;
    bool reply;  // a control request waits for it (false: --phase at start)
  };
  std::optional<PendingBegin> pending_begin_;
  std::vector<std::string> expected_units_;     // the studio's cameras with a unit_id, sorted
  std::set<std::string> missing_at_begin_;      // expected units not connected when the running phase began
  int64_t phase_began_ns_ = 0;
  std::vector<LateJoin> late_joins_;
  std::optional<PhaseMode> mode_all_;            // `ctl mode` for every unit, until the next phase change
  std::map<std::string, PhaseMode> mode_of_unit_;  // `ctl mode --unit U`, until the next phase change
  bool stop_requested_ = false;
  std::vector<CaptureMark> captures_;
  std::map<std::string, std::deque<std::pair<int64_t, int64_t>>> rig_frames_;  // unit → (host ns, capture ns)
  uint64_t recorded_at_last_status_ = 0;
  int64_t last_status_ns_ = 0;
};

void Server::PrepareSession() {
  if (!std::filesystem::exists(paths_.SessionYaml())) {
    session::PrepareSessionFolder(paths_.root(), false);
    session::SessionInfo info;
    info.kind = session::SessionKind::kLive;
    info.name = std::filesystem::absolute(paths_.root()).lexically_normal().filename().string();
    info.start_time_ns = wire::RealtimeNowNs();
    info.lightcap_version = LIGHTCAP_VERSION;
    session::WriteSessionInfo(info, paths_.SessionYaml());
  }
  if (!o_.studio_yaml.empty()) {
    studio_ = LoadStudio(o_.studio_yaml);
    if (!std::filesystem::exists(paths_.StudioYaml())) SaveStudio(studio_, paths_.StudioYaml());
  } else {
    if (!std::filesystem::exists(paths_.StudioYaml()))
      throw InputError(paths_.StudioYaml().string() + ": no studio description (pass --studio STUDIO.yaml)");
    studio_ = session::ReadSessionStudio(paths_);
  }
  std::filesystem::create_directories(paths_.LogDir());
  for (const StudioCamera& c : studio_.cameras)
    if (!c.unit_id.empty() && c.role != CameraRole::kProbe) expected_units_.push_back(c.unit_id);
  std::sort(expected_units_.begin(), expected_units_.end());
  expected_units_.erase(std::unique(expected_units_.begin(), expected_units_.end()), expected_units_.end());
  counters_.units_expected = expected_units_;
  if (!o_.insecure) {
    for (const StudioCamera& c : studio_.cameras) {
      if (!c.unit_id.empty() && c.curve_public_key.empty())
        std::fprintf(stderr, "serve: warning: camera '%s' (unit '%s') has no curve_public_key in the studio "
                     "description: that unit cannot connect\n", c.id.c_str(), c.unit_id.c_str());
    }
  }
  // Resume: the watermarks from what the log holds (a restarted host loses nothing and records no duplicate).
  // The log is read before the writer opens it (which truncates a torn tail).
  ingest_ = std::make_unique<Ingest>(studio_, nullptr, !o_.insecure);
  if (std::filesystem::exists(paths_.FeaturesLog())) {
    session::SessionLogReader reader(std::vector<std::filesystem::path>{paths_.FeaturesLog()});
    const uint64_t resumed = ingest_->Resume(reader);
    phase_ = ingest_->resumed_phase();
    std::fprintf(stderr, "serve: resumed %s: %s; %llu unit messages already recorded; phase %s\n",
                 paths_.FeaturesLog().string().c_str(), reader.Summary().c_str(),
                 static_cast<unsigned long long>(resumed), PhaseName(phase_));
  }
  log_ = std::make_unique<session::SessionLogWriter>(paths_.FeaturesLog(), o_.fsync);
  if (!log_->resume().set_aside.empty())
    std::fprintf(stderr, "serve: set aside the %llu bytes cut from the end of %s in %s\n",
                 static_cast<unsigned long long>(log_->resume().torn_bytes_dropped),
                 paths_.FeaturesLog().string().c_str(), log_->resume().set_aside.string().c_str());
  ingest_->SetLog(log_.get());
}

void Server::Bind() {
  context_ = zmq_ctx_new();
  std::set<std::string> allowed;
  for (const StudioCamera& c : studio_.cameras)
    if (!c.curve_public_key.empty()) allowed.insert(c.curve_public_key);
  router_ = zmq_socket(context_, ZMQ_ROUTER);
  int one = 1, linger = 0, hwm = 100000;
  zmq_setsockopt(router_, ZMQ_ROUTER_HANDOVER, &one, sizeof one);
  // A send to a unit that is no longer connected fails (EHOSTUNREACH) instead of vanishing: a phase end then does
  // not wait for the acknowledgement of a unit that has gone.
  zmq_setsockopt(router_, ZMQ_ROUTER_MANDATORY, &one, sizeof one);
  zmq_setsockopt(router_, ZMQ_LINGER, &linger, sizeof linger);
  zmq_setsockopt(router_, ZMQ_RCVHWM, &hwm, sizeof hwm);
  zmq_setsockopt(router_, ZMQ_SNDHWM, &hwm, sizeof hwm);
  if (!o_.insecure) {
    const std::string secret = net::ReadCurveKey(o_.secret_key_file, net::CurveKeyKind::kSecret);
    // CURVE clients whose public key is in the allow-list pass with user id = their Z85 key; every other is refused
    // and counted (zap_refused), the first three and every 100th with one line on stderr.
    zap_ = std::make_unique<net::ZapAuthenticator>(context_, allowed, [](const net::ZapRefusal& r) {
      if (r.refused <= 3 || r.refused % 100 == 0) {
        std::fprintf(stderr,
                     "serve: refused a unit from %s: its CURVE key %s is not in the studio's allow-list "
                     "(%llu refused so far)\n",
                     r.address.empty() ? "?" : r.address.c_str(),
                     r.public_z85.empty() ? "(none)" : r.public_z85.c_str(),
                     static_cast<unsigned long long>(r.refused));
      }
    });
    zmq_setsockopt(router_, ZMQ_CURVE_SERVER, &one, sizeof one);
    zmq_setsockopt(router_, ZMQ_CURVE_SECRETKEY, secret.c_str(), 41);
  }
  // Binding again right after a kill -9 of the previous host: the port may linger for a moment.
  int rc = -1;
  for (int attempt = 0; attempt < 100 && rc != 0; ++attempt) {
    rc = zmq_bind(router_, o_.bind.c_str());
    if (rc != 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (rc != 0) throw InputError("serve: cannot bind " + o_.bind + ": " + zmq_strerror(zmq_errno()));
  control_ = zmq_socket(context_, ZMQ_REP);
  zmq_setsockopt(control_, ZMQ_LINGER, &linger, sizeof linger);
  if (zmq_bind(control_, o_.control_bind.c_str()) != 0)
    throw InputError("serve: cannot bind the control endpoint " + o_.control_bind + ": " + zmq_strerror(zmq_errno()));
  char endpoint[256];
  size_t size = sizeof endpoint;
  zmq_getsockopt(router_, ZMQ_LAST_ENDPOINT, endpoint, &size);
  counters_.data_endpoint = endpoint;
  size = sizeof endpoint;
  zmq_getsockopt(control_, ZMQ_LAST_ENDPOINT, endpoint, &size);
  counters_.control_endpoint = endpoint;
  json info{{"format", "lightcap.serve/1"}, {"data_endpoint", counters_.data_endpoint},
            {"control_endpoint", counters_.control_endpoint}, {"pid", static_cast<int64_t>(::getpid())}};
  WriteTextFileAtomically(paths_.root() / "serve.json", info.dump(2) + "\n");
}

bool Server::SendCommand(const UnitStatus& unit, v1::Command command) {
  if (unit.routing_id.empty()) return false;
  v1::Envelope e;
  *e.mutable_command() = std::move(command);
  wire::FillHeader("host", boot_id_, ++sequence_, 0, e.mutable_header());
  std::string bytes;
  if (!wire::EncodeEnvelope(e, &bytes)) return false;
  if (zmq_send(router_, unit.routing_id.data(), unit.routing_id.size(), ZMQ_SNDMORE | ZMQ_DONTWAIT) < 0) return false;
  zmq_send(router_, bytes.data(), bytes.size(), ZMQ_DONTWAIT);
  ++counters_.commands_sent;
  return true;
}

void Server::SetModeAll(v1::Phase phase, uint64_t command_id, std::set<std::string>* units) {
  const PhaseMode m = ModeOfPhase(phase);
  for (const auto& [id, u] : ingest_->units()) {
    if (u.routing_id.empty()) continue;
    v1::Command c;
    c.set_command_id(command_id);
    c.mutable_set_mode()->set_mode(m.mode);
    c.mutable_set_mode()->set_pattern_every_nth_frame(m.pattern_every_nth);
    if (SendCommand(u, c) && units != nullptr) units->insert(id);
  }
}

void Server::SendReceipts(bool periodic) {
  for (const ReceiptDue& d : ingest_->TakeReceipts(periodic)) {
    v1::Envelope e;
    e.mutable_receipt()->set_boot_id(d.boot_id);
    e.mutable_receipt()->set_through_sequence(d.through);
    wire::FillHeader("host", boot_id_, ++sequence_, 0, e.mutable_header());
    std::string bytes;
    if (!wire::EncodeEnvelope(e, &bytes)) continue;
    if (zmq_send(router_, d.routing_id.data(), d.routing_id.size(), ZMQ_SNDMORE | ZMQ_DONTWAIT) < 0) continue;
    zmq_send(router_, bytes.data(), bytes.size(), ZMQ_DONTWAIT);
    ++counters_.receipts_sent;
  }
}

void Server::ReceiveData(int64_t now) {
  ReceiveBatch(now);
  ingest_->Flush();  // the batch is in the log before any receipt covers it
}

void Server::ReceiveBatch(int64_t now) {
  for (int batch = 0; batch < 4096; ++batch) {
    zmq_msg_t id, body;
    zmq_msg_init(&id);
    if (zmq_msg_recv(&id, router_, ZMQ_DONTWAIT) < 0) {
      zmq_msg_close(&id);
      return;
    }
    const std::string routing(static_cast<const char*>(zmq_msg_data(&id)), zmq_msg_size(&id));
    zmq_msg_close(&id);
    zmq_msg_init(&body);
    if (zmq_msg_recv(&body, router_, 0) < 0) {
      zmq_msg_close(&body);
      return;
    }
    bool extra_frames = false;
    while (zmq_msg_more(&body)) {  // one frame = one Envelope: anything more is malformed, drained
      extra_frames = true;
      zmq_msg_t rest;
      zmq_msg_init(&rest);
      zmq_msg_recv(&rest, router_, 0);
      const bool more = zmq_msg_more(&rest);
      zmq_msg_close(&rest);
      if (!more) break;
    }
    const char* user = o_.insecure ? nullptr : zmq_msg_gets(&body, "User-Id");
    now = wire::RealtimeNowNs();  // arrival time of this message, not of the batch
    const IngestResult r = extra_frames ? ingest_->OnMessage("", 0, "", routing, now)
                                        : ingest_->OnMessage(zmq_msg_data(&body), zmq_msg_size(&body),
                                                             user != nullptr ? user : "", routing, now);
    zmq_msg_close(&body);
    if (r.outcome != IngestOutcome::kRecorded) continue;
    const v1::Envelope& e = *r.envelope;
    if (e.has_hello()) {
      if (const UnitStatus* u = ingest_->FindUnit(e.header().unit_id())) OnHello(*u, now);
    } else if (e.has_features() && e.features().markers_size() > 0) {
      rig_frames_[e.header().unit_id()].emplace_back(now, e.header().capture_timestamp_ns());
    }
  }
}

PhaseMode Server::ModeForUnit(const std::string& unit_id) const {
  if (pending_end_) return ModeOfPhase(v1::PHASE_UNSPECIFIED);  // the phase is ending: idle
  if (const auto it = mode_of_unit_.find(unit_id); it != mode_of_unit_.end()) return it->second;
  if (mode_all_) return *mode_all_;
  return ModeOfPhase(phase_);
}

void Server::OnHello(const UnitStatus& u, int64_t now) {
  // A (re)connected unit: tell it the mode it would have now had it been there all along.
  const PhaseMode m = ModeForUnit(u.unit_id);
  v1::Command c;
  c.set_command_id(next_command_id_++);
  c.mutable_set_mode()->set_mode(m.mode);
  c.mutable_set_mode()->set_pattern_every_nth_frame(m.pattern_every_nth);
  SendCommand(u, c);
  if (!u.known_to_studio)
    std::fprintf(stderr, "serve: warning: unit '%s' (camera '%s') is not in the studio description; its "
                 "messages are recorded, calibration will ignore them\n", u.unit_id.c_str(), u.camera_id.c_str());
  // An expected unit that was missing when the running phase began: it joins late and has missed what the phase
  // showed until now (the log and status say so; calibrate lists the views it missed).
  if (phase_ != v1::PHASE_UNSPECIFIED && !pending_end_ && missing_at_begin_.erase(u.unit_id) > 0) {
    LateJoin j{u.unit_id, PhaseName(phase_), static_cast<double>(now - phase_began_ns_) * 1e-9};
    std::fprintf(stderr, "serve: unit '%s' joined phase %s %.1f s after it began: it missed what the phase showed "
                 "before; told %s\n", j.unit_id.c_str(), j.phase.c_str(), j.after_s,
                 m.mode == v1::MODE_TRACKING ? "tracking" : m.mode == v1::MODE_CALIBRATION ? "calibration" : "idle");
    late_joins_.push_back(std::move(j));
    counters_.late_joins = late_joins_;
  }
}

std::vector<std::string> Server::MissingUnits(int64_t now) const {
  std::vector<std::string> missing;
  for (const std::string& unit : expected_units_) {
    const auto it = ingest_->units().find(unit);
    const bool connected = it != ingest_->units().end() && !it->second.routing_id.empty() &&
                           it->second.hellos > 0 && now - it->second.last_seen_ns < kConnectedNs;
    if (!connected) missing.push_back(unit);
  }
  return missing;
}

json Server::BeginPhase(v1::Phase phase, int64_t now, int64_t requested_ns) {
  v1::SessionRecord record;
  record.mutable_phase()->set_phase(phase);
  record.mutable_phase()->set_begin(true);
  ingest_->RecordHostEvent(record, now);
  phase_ = phase;
  phase_began_ns_ = now;
  counters_.phase = PhaseName(phase);
  mode_all_.reset();  // the phase sets every unit's mode
  mode_of_unit_.clear();
  std::set<std::string> units;
  SetModeAll(phase, next_command_id_++, &units);
  const std::vector<std::string> missing = MissingUnits(now);
  missing_at_begin_ = std::set<std::string>(missing.begin(), missing.end());
  const double waited_s = static_cast<double>(now - requested_ns) * 1e-9;
  if (missing.empty()) {
    std::fprintf(stderr, "serve: phase %s begins: all %zu expected units connected (waited %.1f s)\n",
                 PhaseName(phase), expected_units_.size(), waited_s);
  } else {
    std::fprintf(stderr, "serve: phase %s begins with %zu of %zu expected units after waiting %.1f s; not connected: "
                 "%s (each gets the phase's mode when it connects, and misses what the phase shows before)\n",
                 PhaseName(phase), expected_units_.size() - missing.size(), expected_units_.size(), waited_s,
                 JoinNames(missing).c_str());
  }
  return json{{"ok", true}, {"phase", PhaseName(phase)}, {"action", "begin"}, {"units", units.size()},
              {"units_missing", missing}, {"waited_s", waited_s}};
}

void Server::FinishPhaseBegin(int64_t now, bool force) {
  if (!pending_begin_) return;
  if (!force && now < pending_begin_->deadline_ns && !MissingUnits(now).empty()) return;
  const PendingBegin begin = *pending_begin_;
  pending_begin_.reset();
  const json reply = BeginPhase(begin.phase, now, begin.requested_ns);
  if (begin.reply) Reply(reply);
}

void Server::FinishPhaseEnd(int64_t now, bool force) {
  if (!pending_end_) return;
  std::vector<std::string> late;
  const std::map<std::string, AckSeen>* acks = ingest_->AcksOf(pending_end_->command_id);
  for (const std::string& unit : pending_end_->units) {
    const UnitStatus* u = ingest_->FindUnit(unit);
    const Watermark* w = ingest_->RunWatermark(unit);
    const auto ack = acks != nullptr ? acks->find(unit) : decltype(acks->end()){};
    const bool synced = acks != nullptr && ack != acks->end() && u != nullptr && ack->second.boot_id == u->boot_id &&
                        w != nullptr && w->through() >= ack->second.sequence;
    if (!synced) late.push_back(unit);
  }
  if (!late.empty() && !force && now < pending_end_->deadline_ns) return;
  v1::SessionRecord record;
  record.mutable_phase()->set_phase(pending_end_->phase);
  record.mutable_phase()->set_begin(false);
  ingest_->RecordHostEvent(record, now);
  json reply{{"ok", true}, {"phase", PhaseName(pending_end_->phase)}, {"action", "end"},
             {"units_synced", pending_end_->units.size() - late.size()}, {"units_late", late}};
  if (!late.empty())
    std::fprintf(stderr, "serve: phase %s ended without every unit's acknowledgement (%zu late)\n",
                 PhaseName(pending_end_->phase), late.size());
  pending_end_.reset();
  phase_ = v1::PHASE_UNSPECIFIED;
  counters_.phase = "none";
  Reply(reply);
}

void Server::EvaluateCaptures(int64_t now, bool all) {
  for (CaptureMark& m : captures_) {
    if (m.evaluated || (!all && now - m.marked_host_ns < kCaptureEvaluateAfterNs)) continue;
    m.evaluated = true;
    int units_with_rig = 0;
    std::string list;
    for (const auto& [unit, frames] : rig_frames_) {
      int n = 0;
      for (const auto& [host, cap] : frames)
        if (cap >= m.capture_timestamp_ns - kCaptureHalfWindowNs && cap <= m.capture_timestamp_ns + kCaptureHalfWindowNs)
          ++n;
      m.frames_by_unit.emplace_back(unit, n);
      if (n > 0) {
        ++units_with_rig;
        list += (list.empty() ? "" : ", ") + unit + " " + std::to_string(n);
      }
    }
    double lo = 1e300, hi = -1e300;
    for (const auto& [id, u] : ingest_->units()) {
      if (!u.clock_offset_ms || now - u.last_seen_ns > 3 * kNsPerS) continue;
      lo = std::min(lo, *u.clock_offset_ms);
      hi = std::max(hi, *u.clock_offset_ms);
    }
    m.clock_offset_spread_ms = hi >= lo ? hi - lo : 0.0;
    char text[160];
    std::snprintf(text, sizeof text, "; unit clock offsets spread %.2f ms (allowed %.0f ms)", m.clock_offset_spread_ms,
                  kAllowedOffsetSpreadMs);
    m.verdict = "capture " + std::to_string(m.probe_index) + " (" + m.purpose + "): the rig in " +
                std::to_string(units_with_rig) + " units within ±0.5 s (" + (list.empty() ? "none" : list) + ")" +
                text;
    if (units_with_rig < 2) m.verdict += " — WARNING: registration needs the rig in at least 2 witnesses";
    if (m.clock_offset_spread_ms > kAllowedOffsetSpreadMs)
      m.verdict += " — WARNING: the units' clocks disagree by more than the still window allows (check chrony/PTP)";
    std::fprintf(stderr, "serve: %s\n", m.verdict.c_str());
  }
  for (auto& [unit, frames] : rig_frames_)
    while (!frames.empty() && frames.front().first < now - kRecentFramesNs) frames.pop_front();
}

void Server::Reply(const json& reply) {
  const std::string text = reply.dump();
  zmq_send(control_, text.data(), text.size(), 0);
}

json Server::HandleControl(const json& q, int64_t now, bool* deferred) {
  const std::string op = q.value("op", "");
  if (op == "status") {
    counters_.now_ns = now;
    counters_.units_missing = MissingUnits(now);
    ingest_->UpdateRates(now);
    return json{{"ok", true}, {"status", StatusJson(*ingest_, counters_, captures_)}};
  }
  if (op == "stop") {
    stop_requested_ = true;
    return json{{"ok", true}};
  }
  if (op == "phase") return HandlePhase(q, now, deferred);
  if (op == "capture") {
    if (!q.contains("probe_index") || !q["probe_index"].is_number_unsigned())
      return json{{"ok", false}, {"error", "capture: probe_index (a non-negative integer) is required"}};
    v1::SessionRecord record;
    v1::ProbeCaptureEvent* c = record.mutable_probe_capture();
    c->set_probe_index(q["probe_index"].get<uint32_t>());
    c->set_capture_timestamp_ns(q.value("capture_timestamp_ns", now));
    const std::string purpose = q.value("purpose", "lights");
    if (purpose != "lights" && purpose != "hand_eye")
      return json{{"ok", false}, {"error", "capture: purpose must be lights or hand_eye"}};
    c->set_purpose(purpose == "hand_eye" ? v1::CAPTURE_HAND_EYE : v1::CAPTURE_LIGHTS);
    for (const auto& f : q.value("image_files", json::array())) c->add_image_files(f.get<std::string>());
    for (const auto& t : q.value("exposure_times_s", json::array())) {
      const double s = t.get<double>();
      if (!std::isfinite(s) || s <= 0) return json{{"ok", false}, {"error", "capture: exposure_times_s must be > 0 s"}};
      c->add_exposure_times_s(s);
    }
    if (c->exposure_times_s_size() != 0 && c->exposure_times_s_size() != c->image_files_size())
      return json{{"ok", false}, {"error", "capture: one exposure_times_s per image file"}};
    CaptureMark m;
    m.probe_index = c->probe_index();
    m.purpose = purpose;
    m.capture_timestamp_ns = c->capture_timestamp_ns();
    m.marked_host_ns = now;
    ingest_->RecordHostEvent(record, now);
    captures_.push_back(std::move(m));
    return json{{"ok", true}, {"probe_index", c->probe_index()}};
  }
  if (op == "mode") return HandleMode(q);
  return json{{"ok", false}, {"error", "op: expected status, phase, capture, mode or stop, got '" + op + "'"}};
}

json Server::HandlePhase(const json& q, int64_t now, bool* deferred) {
  const auto phase = PhaseFromName(q.value("phase", ""));
  const std::string action = q.value("action", "");
  if (!phase) return json{{"ok", false}, {"error", "phase: expected calibration, probing or hand_eye"}};
  if (action == "begin") {
    if (phase_ != v1::PHASE_UNSPECIFIED)
      return json{{"ok", false}, {"error", std::string("phase ") + PhaseName(phase_) + " is running: end it first"}};
    if (pending_begin_)
      return json{{"ok", false}, {"error", std::string("phase ") + PhaseName(pending_begin_->phase) +
                                               " is waiting for its units: end it first"}};
    const json wait = q.value("wait_s", json(o_.phase_wait_s));
    if (!wait.is_number() || !std::isfinite(wait.get<double>()) || wait.get<double>() < 0)
      return json{{"ok", false}, {"error", "phase: wait_s must be a number of seconds ≥ 0"}};
    const std::vector<std::string> missing = MissingUnits(now);
    if (wait.get<double>() == 0 || missing.empty()) return BeginPhase(*phase, now, now);
    // Wait for the expected units (the reply is deferred; the units stay idle meanwhile).
    pending_begin_ = PendingBegin{*phase, now, now + static_cast<int64_t>(wait.get<double>() * 1e9), true};
    std::fprintf(stderr, "serve: phase %s: waiting up to %.1f s for %zu of %zu expected units: %s\n", PhaseName(*phase),
                 wait.get<double>(), missing.size(), expected_units_.size(), JoinNames(missing).c_str());
    *deferred = true;
    return {};
  }
  if (action == "end") {
    if (pending_begin_ && pending_begin_->phase == *phase) {  // --phase at start, still waiting: it never began
      pending_begin_.reset();
      return json{{"ok", true}, {"phase", PhaseName(*phase)}, {"action", "end"}, {"units_synced", 0},
                  {"units_late", json::array()}, {"began", false}};
    }
    if (phase_ != *phase) return json{{"ok", false}, {"error", std::string("phase ") + PhaseName(*phase) + " is not running"}};
    // Idle every unit, then log the end once each has delivered everything it produced before the switch
    // (its ack's sequence is settled), so that no frame of the phase lands after the end record.
    PendingEnd end{*phase, next_command_id_++, {}, now + static_cast<int64_t>(o_.phase_sync_timeout_s * 1e9)};
    SetModeAll(v1::PHASE_UNSPECIFIED, end.command_id, &end.units);
    mode_all_.reset();
    mode_of_unit_.clear();
    pending_end_ = std::move(end);
    *deferred = true;
    return {};
  }
  return json{{"ok", false}, {"error", "action: expected begin or end"}};
}

json Server::HandleMode(const json& q) {
  const std::string mode = q.value("mode", ""), unit = q.value("unit", "");
  const v1::Mode m = mode == "idle" ? v1::MODE_IDLE : mode == "calibration" ? v1::MODE_CALIBRATION
                     : mode == "tracking" ? v1::MODE_TRACKING : v1::MODE_UNSPECIFIED;
  if (m == v1::MODE_UNSPECIFIED) return json{{"ok", false}, {"error", "mode: expected idle, calibration or tracking"}};
  const bool known = unit.empty() || ingest_->units().count(unit) > 0 ||
                     std::binary_search(expected_units_.begin(), expected_units_.end(), unit);
  if (!known)
    return json{{"ok", false}, {"error", "mode: unit '" + unit + "' is neither connected nor in the studio description"}};
  const PhaseMode pm{m, std::max(1u, q.value("pattern_every_nth_frame", 1u))};
  // It sticks: a unit that connects later (or reconnects) is told it at its hello, until the next phase change.
  if (unit.empty()) {
    mode_all_ = pm;
    mode_of_unit_.clear();
  } else {
    mode_of_unit_[unit] = pm;
  }
  v1::Command c;
  c.set_command_id(next_command_id_++);
  c.mutable_set_mode()->set_mode(pm.mode);
  c.mutable_set_mode()->set_pattern_every_nth_frame(pm.pattern_every_nth);
  std::set<std::string> sent;
  for (const auto& [id, u] : ingest_->units()) {
    if (!unit.empty() && id != unit) continue;
    if (SendCommand(u, c)) sent.insert(id);
  }
  // Expected units it could not be sent to (never connected, or gone: ROUTER_MANDATORY refuses the send) get it
  // at their next hello.
  std::vector<std::string> later;
  for (const std::string& e : expected_units_)
    if ((unit.empty() || e == unit) && sent.count(e) == 0) later.push_back(e);
  return json{{"ok", true}, {"units", sent.size()}, {"command_id", c.command_id()}, {"at_hello", later}};
}

void Server::ReceiveControl(int64_t now) {
  if (pending_end_ || (pending_begin_ && pending_begin_->reply)) return;  // REP: the deferred reply comes first
  zmq_msg_t msg;
  zmq_msg_init(&msg);
  if (zmq_msg_recv(&msg, control_, ZMQ_DONTWAIT) < 0) {
    zmq_msg_close(&msg);
    return;
  }
  const std::string text(static_cast<const char*>(zmq_msg_data(&msg)), zmq_msg_size(&msg));
  zmq_msg_close(&msg);
  json reply;
  bool deferred = false;
  try {
    const json request = json::parse(text);
    const std::string problem = ControlRequestProblem(request);  // a field of the wrong type or range
    reply = problem.empty() ? HandleControl(request, now, &deferred) : json{{"ok", false}, {"error", problem}};
  } catch (const json::exception& e) {
    reply = json{{"ok", false}, {"error", std::string("control request is not valid JSON: ") + e.what()}};
  }
  if (!deferred) Reply(reply);
}

void Server::WriteStatus(int64_t now, bool line) {
  counters_.now_ns = now;
  counters_.units_missing = MissingUnits(now);
  counters_.zap_refused = zap_ ? zap_->refused() : 0;
  const double dt = static_cast<double>(now - last_status_ns_) * 1e-9;
  if (dt > 0) counters_.messages_per_s = static_cast<double>(ingest_->recorded() - recorded_at_last_status_) / dt;
  recorded_at_last_status_ = ingest_->recorded();
  last_status_ns_ = now;
  ingest_->UpdateRates(now);
  const json status = StatusJson(*ingest_, counters_, captures_);
  WriteTextFileAtomically(paths_.root() / "status.json", status.dump(2) + "\n");
  if (line) std::fprintf(stderr, "%s\n", StatusLine(status).c_str());
}

int Server::Run() {
  PrepareSession();
  Bind();
  counters_.started_ns = last_status_ns_ = wire::RealtimeNowNs();
  counters_.phase = PhaseName(phase_);
  std::fprintf(stderr, "serve: %s: units connect to %s, control on %s%s\n", paths_.root().string().c_str(),
               counters_.data_endpoint.c_str(), counters_.control_endpoint.c_str(),
               o_.insecure ? " (INSECURE: no CURVE, no authentication)" : "");
  if (o_.initial_phase && phase_ == v1::PHASE_UNSPECIFIED) {
    // Like a request, but nobody waits for the reply: it begins once the expected units are there (or later).
    const int64_t now = wire::RealtimeNowNs();
    pending_begin_ = PendingBegin{*o_.initial_phase, now, now + static_cast<int64_t>(o_.phase_wait_s * 1e9), false};
    FinishPhaseBegin(now, expected_units_.empty() || o_.phase_wait_s == 0);
  }
  auto next_receipts = std::chrono::steady_clock::now();
  auto next_status = next_receipts + std::chrono::seconds(1);
  auto next_line = next_receipts + std::chrono::milliseconds(static_cast<int>(o_.status_interval_s * 1000));
  while (!stop_ && !stop_requested_) {
    zmq_pollitem_t items[2] = {{router_, 0, ZMQ_POLLIN, 0}, {control_, 0, ZMQ_POLLIN, 0}};
    const bool control_waits = pending_end_ || (pending_begin_ && pending_begin_->reply);  // a deferred reply first
    zmq_poll(items, control_waits ? 1 : 2, 5);
    const int64_t now = wire::RealtimeNowNs();
    ReceiveData(now);
    SendReceipts(false);  // after a hello at once
    ReceiveControl(now);
    FinishPhaseBegin(now, false);
    FinishPhaseEnd(now, false);
    const auto t = std::chrono::steady_clock::now();
    if (t >= next_receipts) {
      SendReceipts(true);
      next_receipts = t + std::chrono::milliseconds(o_.receipt_ms);
    }
    if (t >= next_status) {
      EvaluateCaptures(now, false);
      const bool line = o_.status_interval_s > 0 && t >= next_line;
      if (line) next_line = t + std::chrono::milliseconds(static_cast<int>(o_.status_interval_s * 1000));
      WriteStatus(now, line);
      next_status = t + std::chrono::seconds(1);
    }
  }
  const int64_t now = wire::RealtimeNowNs();
  if (pending_begin_ && pending_begin_->reply)
    Reply(json{{"ok", false}, {"error", "the host stopped before the phase began"}});
  pending_begin_.reset();
  FinishPhaseEnd(now, true);
  EvaluateCaptures(now, true);
  WriteStatus(now, false);
  log_->Close();
  std::filesystem::remove(paths_.root() / "serve.json");  // no host records this session any more
  const json status = StatusJson(*ingest_, counters_, captures_);
  std::fprintf(stderr, "%s; stopped\n", StatusLine(status).c_str());
  zmq_close(router_);
  zmq_close(control_);
  zap_.reset();
  zmq_ctx_term(context_);
  return 0;
}

}  // namespace

std::optional<v1::Phase> PhaseFromName(const std::string& name) {
  if (name == "calibration") return v1::PHASE_CALIBRATION;
  if (name == "probing") return v1::PHASE_PROBING;
  if (name == "hand_eye") return v1::PHASE_HAND_EYE;
  return std::nullopt;
}

const char* PhaseName(v1::Phase phase) {
  switch (phase) {
    case v1::PHASE_CALIBRATION: return "calibration";
    case v1::PHASE_PROBING: return "probing";
    case v1::PHASE_HAND_EYE: return "hand_eye";
    default: return "none";
  }
}

int RunServer(const ServeOptions& options, const std::atomic<bool>& stop) {
  if (!options.insecure && options.secret_key_file.empty())
    throw InputError("serve: --key HOST.key (the host's CURVE secret key) is required; --insecure for development");
  Server server(options, stop);
  return server.Run();
}

}  // namespace lightcap::serve
