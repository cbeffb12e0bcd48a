// Envelope decoding and validation: every way a message can be malformed has a status.
#include "common/wire/envelope.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <random>
#include <vector>

namespace lightcap::wire {
namespace {

bool Finite(double v) { return std::isfinite(v); }

DecodeStatus Invalid(std::string* why, const std::string& reason) {
  if (why != nullptr) *why = reason;
  return DecodeStatus::kInvalidPayload;
}

DecodeStatus ValidateFeatures(const v1::FeatureFrame& f, std::string* why) {
  for (int i = 0; i < f.markers_size(); ++i) {
    const v1::MarkerDetection& m = f.markers(i);
    if (!Finite(m.x()) || !Finite(m.y()) || !Finite(m.area_px()) || !Finite(m.quality()) ||
        !Finite(m.sigma_px())) {
      return Invalid(why, "feature frame: marker " + std::to_string(i) + " has a non-finite value");
    }
    if (m.color_class().empty()) {
      return Invalid(why, "feature frame: marker " + std::to_string(i) + " has no colour class");
    }
    if (m.area_px() < 0 || m.sigma_px() < 0) {
      return Invalid(why, "feature frame: marker " + std::to_string(i) + " has a negative area or sigma");
    }
    if (m.quality() < 0 || m.quality() > 1) {
      return Invalid(why, "feature frame: marker " + std::to_string(i) + " quality " + std::to_string(m.quality()) +
                              " is outside [0, 1]");
    }
  }
  if (!Finite(f.exposure_us()) || !Finite(f.analogue_gain()) || !Finite(f.detect_time_ms())) {
    return Invalid(why, "feature frame: non-finite exposure, gain or detect time");
  }
  if (f.has_pattern()) {
    const v1::PatternDetection& p = f.pattern();
    if (p.xy_size() % 2 != 0) {
      return Invalid(why, "feature frame: pattern xy has " + std::to_string(p.xy_size()) + " values (odd)");
    }
    const int num_points = p.xy_size() / 2;
    for (double v : p.xy()) {
      if (!Finite(v)) return Invalid(why, "feature frame: pattern has a non-finite coordinate");
    }
    if (p.rows() == 0 || p.cols() == 0) return Invalid(why, "feature frame: pattern rows/cols are zero");
    const uint64_t capacity = uint64_t{p.rows()} * p.cols();
    if (p.point_index_size() == 0) {
      if (static_cast<uint64_t>(num_points) != capacity) {
        return Invalid(why, "feature frame: complete pattern has " + std::to_string(num_points) +
                                " points, expected rows*cols = " + std::to_string(capacity));
      }
    } else {
      if (p.point_index_size() != num_points) {
        return Invalid(why, "feature frame: pattern has " + std::to_string(num_points) + " points but " +
                                std::to_string(p.point_index_size()) + " point indices");
      }
      for (uint32_t index : p.point_index()) {
        if (index >= capacity) {
          return Invalid(why, "feature frame: pattern point index " + std::to_string(index) + " >= rows*cols");
        }
      }
      // Each grid point at most once: a repeated index would give one pattern point two image positions.
      std::vector<uint32_t> sorted(p.point_index().begin(), p.point_index().end());
      std::sort(sorted.begin(), sorted.end());
      if (const auto dup = std::adjacent_find(sorted.begin(), sorted.end()); dup != sorted.end()) {
        return Invalid(why, "feature frame: pattern point index " + std::to_string(*dup) + " appears more than once");
      }
    }
    if (!Finite(p.sigma_px()) || p.sigma_px() < 0) return Invalid(why, "feature frame: bad pattern sigma_px");
  }
  return DecodeStatus::kOk;
}

// Abandoned sequence ranges: each first <= last, ascending and disjoint, below the message's own sequence.
DecodeStatus ValidateRanges(const google::protobuf::RepeatedPtrField<v1::SequenceRange>& ranges, uint64_t sequence,
                            const char* what, std::string* why) {
  uint64_t previous_last = 0;
  for (const v1::SequenceRange& r : ranges) {
    if (r.first() == 0 || r.first() > r.last() || r.last() >= sequence || r.first() <= previous_last) {
      return Invalid(why, std::string(what) + ": abandoned ranges must be ascending, disjoint, 1 <= first <= last "
                                              "< the message's sequence");
    }
    previous_last = r.last();
  }
  return DecodeStatus::kOk;
}

DecodeStatus ValidateHeartbeat(const v1::Heartbeat& h, std::string* why) {
  const v1::UnitStats& s = h.stats();
  if (!Finite(s.fps()) || !Finite(s.detect_time_ms_mean()) || !Finite(s.detect_time_ms_max()) ||
      !Finite(s.temperature_c()) || !Finite(h.uptime_s())) {
    return Invalid(why, "heartbeat: non-finite statistic");
  }
  return DecodeStatus::kOk;
}

DecodeStatus ValidateCommand(const v1::Command& c, std::string* why) {
  if (c.kind_case() == v1::Command::KIND_NOT_SET) return Invalid(why, "command: no command kind set");
  if (c.has_set_exposure()) {
    const v1::SetExposure& e = c.set_exposure();
    if (!Finite(e.exposure_us()) || !Finite(e.analogue_gain()) || e.exposure_us() < 0 || e.analogue_gain() < 0) {
      return Invalid(why, "command: set_exposure has a negative or non-finite value");
    }
  }
  if (c.has_set_thresholds()) {
    const v1::SetThresholds& t = c.set_thresholds();
    if (!Finite(t.min_marker_area_px()) || !Finite(t.max_marker_area_px()) || !Finite(t.min_marker_quality()) ||
        t.min_marker_area_px() < 0 || t.max_marker_area_px() < t.min_marker_area_px() ||
        t.min_marker_quality() < 0 || t.min_marker_quality() > 1) {
      return Invalid(why, "command: set_thresholds out of range (need 0 <= min_area <= max_area, quality in [0,1])");
    }
  }
  return DecodeStatus::kOk;
}

}  // namespace

const char* DecodeStatusName(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kEmpty: return "empty";
    case DecodeStatus::kTooLarge: return "too_large";
    case DecodeStatus::kParseError: return "parse_error";
    case DecodeStatus::kMissingHeader: return "missing_header";
    case DecodeStatus::kWrongSchemaVersion: return "wrong_schema_version";
    case DecodeStatus::kEmptyUnitId: return "empty_unit_id";
    case DecodeStatus::kZeroSequence: return "zero_sequence";
    case DecodeStatus::kNoPayload: return "no_payload";
    case DecodeStatus::kInvalidPayload: return "invalid_payload";
    case DecodeStatus::kCount: break;
  }
  return "unknown";
}

DecodeStatus ValidateEnvelope(const v1::Envelope& envelope, std::string* why) {
  auto fail = [why](DecodeStatus s, const std::string& reason) {
    if (why != nullptr) *why = reason;
    return s;
  };
  if (!envelope.has_header()) return fail(DecodeStatus::kMissingHeader, "no header");
  const v1::Header& h = envelope.header();
  if (h.schema_version() != kSchemaVersion) {
    return fail(DecodeStatus::kWrongSchemaVersion, "schema version " + std::to_string(h.schema_version()) +
                                                       ", this build speaks " + std::to_string(kSchemaVersion));
  }
  if (h.unit_id().empty()) return fail(DecodeStatus::kEmptyUnitId, "header has an empty unit_id");
  if (h.sequence() == 0) return fail(DecodeStatus::kZeroSequence, "header sequence is 0 (sequences start at 1)");
  switch (envelope.payload_case()) {
    case v1::Envelope::PAYLOAD_NOT_SET: return fail(DecodeStatus::kNoPayload, "no payload");
    case v1::Envelope::kFeatures: return ValidateFeatures(envelope.features(), why);
    case v1::Envelope::kHeartbeat:
      if (DecodeStatus s = ValidateHeartbeat(envelope.heartbeat(), why); s != DecodeStatus::kOk) return s;
      return ValidateRanges(envelope.heartbeat().abandoned(), h.sequence(), "heartbeat", why);
    case v1::Envelope::kCommand: return ValidateCommand(envelope.command(), why);
    case v1::Envelope::kHello:
      if (!Finite(envelope.hello().nominal_fps()) || !Finite(envelope.hello().uptime_s())) {
        return Invalid(why, "hello: non-finite nominal_fps or uptime_s");
      }
      return ValidateRanges(envelope.hello().abandoned(), h.sequence(), "hello", why);
    case v1::Envelope::kAck:
      if (!envelope.ack().ok() && envelope.ack().error().empty()) {
        return Invalid(why, "command ack: not ok but no error text");
      }
      return DecodeStatus::kOk;
    case v1::Envelope::kReceipt:
      if (envelope.receipt().boot_id() == 0) return Invalid(why, "receipt: boot_id is 0");
      return DecodeStatus::kOk;
  }
  return fail(DecodeStatus::kNoPayload, "unknown payload");
}

DecodeStatus DecodeEnvelope(const void* data, size_t size, v1::Envelope* out, std::string* why) {
  if (size == 0) {
    if (why != nullptr) *why = "empty message";
    return DecodeStatus::kEmpty;
  }
  if (size > kMaxMessageBytes) {
    if (why != nullptr) *why = "message of " + std::to_string(size) + " bytes exceeds the limit";
    return DecodeStatus::kTooLarge;
  }
  if (!out->ParseFromArray(data, static_cast<int>(size))) {
    if (why != nullptr) *why = "not a lightcap.v1.Envelope (protobuf parse failed)";
    return DecodeStatus::kParseError;
  }
  return ValidateEnvelope(*out, why);
}

bool EncodeEnvelope(const v1::Envelope& envelope, std::string* bytes) {
  bytes->clear();
  return envelope.SerializeToString(bytes);
}

void FillHeader(const std::string& unit_id, uint64_t boot_id, uint64_t sequence, int64_t capture_timestamp_ns,
                v1::Header* header) {
  header->set_schema_version(kSchemaVersion);
  header->set_unit_id(unit_id);
  header->set_boot_id(boot_id);
  header->set_sequence(sequence);
  header->set_capture_timestamp_ns(capture_timestamp_ns);
  header->set_send_timestamp_ns(RealtimeNowNs());
}

int64_t RealtimeNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
}

uint64_t NewBootId() {
  std::random_device device;
  uint64_t id = 0;
  while (id == 0) id = (uint64_t{device()} << 32) ^ device();
  return id;
}

uint64_t WireCounters::dropped() const {
  uint64_t total = 0;
  for (size_t i = 1; i < by_status.size(); ++i) total += by_status[i];
  return total;
}

std::string WireCounters::Summary() const {
  std::string text = "accepted " + std::to_string(accepted()) + ", dropped " + std::to_string(dropped());
  std::string detail;
  for (size_t i = 1; i < by_status.size(); ++i) {
    if (by_status[i] == 0) continue;
    if (!detail.empty()) detail += ", ";
    detail += std::string(DecodeStatusName(static_cast<DecodeStatus>(i))) + " " + std::to_string(by_status[i]);
  }
  return detail.empty() ? text : text + " (" + detail + ")";
}

}  // namespace lightcap::wire
