// The ingest core: decode, authenticate, deduplicate, record, track (docs/serve.md, docs/wire.md "Delivery").
#include "host/serve/ingest.h"

#include <algorithm>

#include "common/base/error.h"

namespace lightcap::serve {
namespace {

constexpr int64_t kFpsWindowNs = 2'000'000'000;
constexpr int64_t kOffsetWindowNs = 5'000'000'000;

void PutVarint(uint64_t v, std::string* out) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}

const google::protobuf::RepeatedPtrField<v1::SequenceRange>* AbandonedOf(const v1::Envelope& e) {
  if (e.has_hello()) return &e.hello().abandoned();
  if (e.has_heartbeat()) return &e.heartbeat().abandoned();
  return nullptr;
}

const std::set<std::string> kNoUnits;

}  // namespace

// ---- Watermark ----

void Watermark::Advance() {
  while (!above_.empty() && above_.begin()->first <= through_ + 1) {
    through_ = std::max(through_, above_.begin()->second);
    above_.erase(above_.begin());
  }
}

bool Watermark::IsSettled(uint64_t s) const {
  if (s <= through_) return true;
  auto it = above_.upper_bound(s);
  if (it == above_.begin()) return false;
  --it;
  return s <= it->second;
}

uint64_t Watermark::SettleRange(uint64_t first, uint64_t last) {
  first = std::max(first, through_ + 1);
  if (first > last) return 0;
  // Count what is new, then merge [first, last] with every interval it touches or adjoins.
  uint64_t covered = 0;
  auto it = above_.upper_bound(first);
  if (it != above_.begin()) {
    auto prev = std::prev(it);
    if (prev->second + 1 >= first) it = prev;
  }
  uint64_t lo = first, hi = last;
  while (it != above_.end() && it->first <= last + 1) {
    const uint64_t a = std::max(it->first, first), b = std::min(it->second, last);
    if (a <= b) covered += b - a + 1;
    lo = std::min(lo, it->first);
    hi = std::max(hi, it->second);
    it = above_.erase(it);
  }
  above_[lo] = hi;
  Advance();
  return (last - first + 1) - covered;
}

bool Watermark::Settle(uint64_t sequence) { return SettleRange(sequence, sequence) == 1; }

uint64_t Watermark::missing() const {
  uint64_t settled_above = 0;
  for (const auto& [a, b] : above_) settled_above += b - a + 1;
  return highest() - through_ - settled_above;
}

// ---- Ingest ----

Ingest::Ingest(const Studio& studio, session::SessionLogWriter* log, bool require_keys)
    : log_(log), require_keys_(require_keys) {
  for (const StudioCamera& c : studio.cameras) {
    if (c.unit_id.empty()) continue;
    studio_units_.insert(c.unit_id);
    camera_of_unit_[c.unit_id] = c.id;
    if (!c.curve_public_key.empty()) units_of_key_[c.curve_public_key].insert(c.unit_id);
  }
}

const std::set<std::string>& Ingest::UnitsOfKey(std::string_view z85) const {
  const auto it = units_of_key_.find(z85);
  return it == units_of_key_.end() ? kNoUnits : it->second;
}

UnitStatus* Ingest::FindUnit(const std::string& unit_id) {
  const auto it = units_.find(unit_id);
  return it == units_.end() ? nullptr : &it->second;
}

const std::map<std::string, AckSeen>* Ingest::AcksOf(uint64_t command_id) const {
  const auto it = acks_.find(command_id);
  return it == acks_.end() ? nullptr : &it->second;
}

const Watermark* Ingest::RunWatermark(const std::string& unit_id) const {
  const auto u = units_.find(unit_id);
  if (u == units_.end()) return nullptr;
  const auto r = runs_.find({unit_id, u->second.boot_id});
  return r == runs_.end() ? nullptr : &r->second.watermark;
}

std::pair<Ingest::Run*, bool> Ingest::RunOf(const v1::Header& h, int64_t host_ns) {
  auto [it, new_run] = runs_.try_emplace({h.unit_id(), h.boot_id()});
  Run& run = it->second;
  if (new_run) {
    auto [unit, new_unit] = units_.try_emplace(h.unit_id());
    if (new_unit) {
      unit->second.unit_id = h.unit_id();
      unit->second.known_to_studio = studio_units_.count(h.unit_id()) != 0;
      unit->second.first_seen_ns = host_ns;
    }
    run.unit = &unit->second;
    run.rates = &rates_[h.unit_id()];
  }
  return {&run, new_run};
}

bool Ingest::Apply(const v1::Envelope& e, int64_t host_ns, std::string_view routing_id, Run& run, bool new_run) {
  const v1::Header& h = e.header();
  if (!routing_id.empty()) run.routing_id = routing_id;
  UnitStatus& u = *run.unit;
  if (!routing_id.empty()) u.routing_id = routing_id;
  const uint64_t seq = h.sequence();
  if (run.watermark.IsSettled(seq)) {
    ++u.duplicates;
    ++duplicates_;
    return false;
  }
  if (new_run && u.boot_id != 0 && u.boot_id != h.boot_id()) {
    // A new run of a unit seen before: it restarted. What its old run never settled is lost.
    ++u.restarts;
    const auto old = runs_.find({h.unit_id(), u.boot_id});
    if (old != runs_.end()) u.last_restart_unsettled = old->second.watermark.missing();
    u.last_restart_gap_s = static_cast<double>(host_ns - u.last_seen_ns) * 1e-9;
  }
  if (new_run) {
    u.boot_id = h.boot_id();
    u.through = u.highest = u.missing = 0;
  }
  if (seq < run.watermark.highest()) ++u.reordered;
  run.watermark.Settle(seq);
  if (const auto* ranges = AbandonedOf(e)) {
    for (const v1::SequenceRange& r : *ranges) {
      // Abandoned sequences the host had not received are lost for good (docs/wire.md "Delivery", rule 5).
      u.abandoned_lost += run.watermark.SettleRange(r.first(), r.last());
    }
  }
  if (h.boot_id() == u.boot_id) {
    u.through = run.watermark.through();
    u.highest = run.watermark.highest();
    u.missing = run.watermark.missing();
  }
  ++u.recorded;
  u.last_seen_ns = host_ns;
  if (e.has_hello()) {
    const v1::UnitHello& hello = e.hello();
    ++u.hellos;
    u.camera_id = hello.camera_id();
    u.hostname = hello.hostname();
    u.software_version = hello.software_version();
    u.source_kind = hello.source_kind();
    u.architecture = hello.architecture();
    u.image_width = static_cast<int>(hello.image_size().width());
    u.image_height = static_cast<int>(hello.image_size().height());
    u.nominal_fps = hello.nominal_fps();
    u.mode = hello.mode();
    u.connected_after_s = hello.uptime_s();
    run.receipt_due = true;
  } else if (e.has_heartbeat()) {
    u.stats = e.heartbeat().stats();
    u.mode = e.heartbeat().mode();
  } else if (e.has_features()) {
    ++u.feature_frames;
    run.rates->frame_times.push_back(host_ns);
  } else if (e.has_ack()) {
    acks_[e.ack().command_id()][h.unit_id()] = AckSeen{h.boot_id(), seq, e.ack().ok(), e.ack().error()};
  }
  if (h.send_timestamp_ns() != 0) {
    run.rates->offsets.emplace_back(host_ns, h.send_timestamp_ns() - host_ns);
  }
  return true;
}

uint64_t Ingest::Resume(session::SessionLogReader& reader) {
  v1::SessionRecord record;
  uint64_t applied = 0;
  while (reader.Next(&record)) {
    last_host_ns_ = std::max(last_host_ns_, record.host_timestamp_ns());
    if (record.has_phase()) resumed_phase_ = record.phase().begin() ? record.phase().phase() : v1::PHASE_UNSPECIFIED;
    if (!record.has_envelope()) continue;
    const auto [run, new_run] = RunOf(record.envelope().header(), record.host_timestamp_ns());
    if (Apply(record.envelope(), record.host_timestamp_ns(), {}, *run, new_run)) ++applied;
  }
  // Nothing resumed is due for a receipt until its unit speaks again (its routing id is unknown until then).
  for (auto& [key, run] : runs_) {
    run.receipt_due = false;
    run.receipted = 0;
  }
  recorded_ = 0;
  duplicates_ = 0;
  for (auto& [id, u] : units_) {
    u.routing_id.clear();
    u.duplicates = 0;
  }
  for (auto& [id, w] : rates_) w = RateWindow{};  // kept: the runs point at them
  return applied;
}

void Ingest::AppendEnvelopeRecord(const void* data, size_t size, int64_t now_ns) {
  if (log_ == nullptr) return;
  // SessionRecord{host_timestamp_ns = 1 (varint), envelope = 10 (length-delimited)}, framed by hand around the
  // bytes as received: the envelope is not serialized a second time.
  record_bytes_.clear();
  record_bytes_.push_back(static_cast<char>(0x08));
  PutVarint(static_cast<uint64_t>(now_ns), &record_bytes_);
  record_bytes_.push_back(static_cast<char>(0x52));
  PutVarint(size, &record_bytes_);
  record_bytes_.append(static_cast<const char*>(data), size);
  log_->StageSerialized(record_bytes_);
}

void Ingest::Flush() {
  if (log_ != nullptr) log_->Flush();
}

IngestResult Ingest::OnMessage(const void* data, size_t size, std::string_view user_id, std::string_view routing_id,
                               int64_t now_ns) {
  IngestResult result;
  result.status = wire::DecodeEnvelope(data, size, &envelope_);
  counters_.Count(result.status);
  if (result.status != wire::DecodeStatus::kOk) {
    result.outcome = IngestOutcome::kMalformed;
    return result;
  }
  if (require_keys_) {
    const std::set<std::string>& allowed = UnitsOfKey(user_id);
    if (allowed.count(envelope_.header().unit_id()) == 0) {
      ++unauthorized_;
      result.outcome = IngestOutcome::kUnauthorized;
      return result;
    }
  }
  now_ns = std::max(now_ns, last_host_ns_);  // host_timestamp_ns never decreases in the log
  result.envelope = &envelope_;
  const auto [run, new_run] = RunOf(envelope_.header(), now_ns);
  if (!new_run && run->watermark.IsSettled(envelope_.header().sequence())) {
    Apply(envelope_, now_ns, routing_id, *run, false);  // counts the duplicate, refreshes the routing id
    result.outcome = IngestOutcome::kDuplicate;
    return result;
  }
  // Log first (docs/wire.md "Delivery", host rule 3): the record is staged here and written by Flush(), which the
  // server calls after every received batch and before any receipt, so a receipt never covers a message that is
  // not in the log.
  AppendEnvelopeRecord(data, size, now_ns);
  last_host_ns_ = now_ns;
  ++recorded_;
  Apply(envelope_, now_ns, routing_id, *run, new_run);
  result.outcome = IngestOutcome::kRecorded;
  return result;
}

void Ingest::RecordHostEvent(v1::SessionRecord record, int64_t now_ns) {
  now_ns = std::max(now_ns, last_host_ns_);
  last_host_ns_ = now_ns;
  record.set_host_timestamp_ns(now_ns);
  if (log_ != nullptr) {
    log_->Flush();  // staged envelopes first: the log keeps arrival order
    log_->Append(record);
  }
}

std::vector<ReceiptDue> Ingest::TakeReceipts(bool periodic) {
  std::vector<ReceiptDue> due;
  for (auto& [key, run] : runs_) {
    if (run.routing_id.empty()) continue;
    const uint64_t through = run.watermark.through();
    if (!(run.receipt_due || (periodic && through != run.receipted))) continue;
    due.push_back({key.first, run.routing_id, key.second, through});
    run.receipted = through;
    run.receipt_due = false;
  }
  return due;
}

void Ingest::UpdateRates(int64_t now_ns) {
  for (auto& [id, w] : rates_) {
    while (!w.frame_times.empty() && w.frame_times.front() < now_ns - kFpsWindowNs) w.frame_times.pop_front();
    while (!w.offsets.empty() && w.offsets.front().first < now_ns - kOffsetWindowNs) w.offsets.pop_front();
    UnitStatus* u = FindUnit(id);
    if (u == nullptr) continue;
    const int64_t span = std::min<int64_t>(kFpsWindowNs, now_ns - u->first_seen_ns);
    u->fps = span > 0 ? static_cast<double>(w.frame_times.size()) / (static_cast<double>(span) * 1e-9) : 0.0;
    if (w.offsets.empty()) continue;
    int64_t best = w.offsets.front().second, worst = best;
    for (const auto& [t, d] : w.offsets) {
      best = std::max(best, d);
      worst = std::min(worst, d);
    }
    u->clock_offset_ms = static_cast<double>(best) * 1e-6;
    u->latency_ms_max = static_cast<double>(best - worst) * 1e-6;
  }
}

}  // namespace lightcap::serve
