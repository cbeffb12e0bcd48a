// Tests of the wire helpers: round trips, every malformed-message status, and random bytes never crash.
#include "common/wire/envelope.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tests/testing/test_support.h"

namespace lightcap::wire {
namespace {

v1::Envelope MakeFeatureFrame(uint64_t sequence) {
  v1::Envelope e;
  FillHeader("w03", 0x1234, sequence, 1'700'000'000'000'000'000, e.mutable_header());
  v1::FeatureFrame* f = e.mutable_features();
  f->set_frame_index(sequence);
  f->mutable_image_size()->set_width(1920);
  f->mutable_image_size()->set_height(1080);
  v1::MarkerDetection* m = f->add_markers();
  m->set_color_class("red");
  m->set_x(812.25);
  m->set_y(401.5);
  m->set_area_px(310);
  m->set_quality(0.93);
  v1::PatternDetection* p = f->mutable_pattern();
  p->set_kind(v1::PATTERN_KIND_ASYMMETRIC_CIRCLES);
  p->set_rows(2);
  p->set_cols(2);
  for (int i = 0; i < 8; ++i) p->add_xy(100.0 + i);
  return e;
}

DecodeStatus RoundTrip(const v1::Envelope& e, std::string* why = nullptr) {
  std::string bytes;
  EXPECT_TRUE(EncodeEnvelope(e, &bytes));
  v1::Envelope decoded;
  return DecodeEnvelope(bytes.data(), bytes.size(), &decoded, why);
}

TEST(Envelope, FeatureFrameRoundTripsExactly) {
  const v1::Envelope e = MakeFeatureFrame(7);
  std::string bytes;
  ASSERT_TRUE(EncodeEnvelope(e, &bytes));
  v1::Envelope decoded;
  ASSERT_EQ(DecodeEnvelope(bytes.data(), bytes.size(), &decoded), DecodeStatus::kOk);
  EXPECT_EQ(decoded.header().unit_id(), "w03");
  EXPECT_EQ(decoded.header().sequence(), 7u);
  EXPECT_EQ(decoded.header().schema_version(), kSchemaVersion);
  EXPECT_EQ(decoded.features().markers(0).x(), 812.25);  // doubles travel bit-exact
  EXPECT_EQ(decoded.SerializeAsString(), bytes);
}

TEST(Envelope, EachMalformedMessageHasItsStatus) {
  v1::Envelope decoded;
  EXPECT_EQ(DecodeEnvelope("", 0, &decoded), DecodeStatus::kEmpty);
  const char garbage[] = {'\xff', '\xff', '\xff', '\xff', '\x0f'};
  EXPECT_EQ(DecodeEnvelope(garbage, sizeof(garbage), &decoded), DecodeStatus::kParseError);
  std::string huge(kMaxMessageBytes + 1, '\0');
  EXPECT_EQ(DecodeEnvelope(huge.data(), huge.size(), &decoded), DecodeStatus::kTooLarge);

  v1::Envelope no_header = MakeFeatureFrame(1);
  no_header.clear_header();
  EXPECT_EQ(RoundTrip(no_header), DecodeStatus::kMissingHeader);

  v1::Envelope v2 = MakeFeatureFrame(1);
  v2.mutable_header()->set_schema_version(2);
  EXPECT_EQ(RoundTrip(v2), DecodeStatus::kWrongSchemaVersion);

  v1::Envelope anonymous = MakeFeatureFrame(1);
  anonymous.mutable_header()->clear_unit_id();
  EXPECT_EQ(RoundTrip(anonymous), DecodeStatus::kEmptyUnitId);

  EXPECT_EQ(RoundTrip(MakeFeatureFrame(0)), DecodeStatus::kZeroSequence);

  v1::Envelope empty_payload = MakeFeatureFrame(1);
  empty_payload.clear_payload();
  EXPECT_EQ(RoundTrip(empty_payload), DecodeStatus::kNoPayload);
}

TEST(Envelope, InvalidPayloadsAreNamed) {
  std::string why;
  v1::Envelope nan_marker = MakeFeatureFrame(1);
  nan_marker.mutable_features()->mutable_markers(0)->set_x(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(RoundTrip(nan_marker, &why), DecodeStatus::kInvalidPayload);
  EXPECT_NE(why.find("marker 0"), std::string::npos) << why;

  v1::Envelope odd = MakeFeatureFrame(1);
  odd.mutable_features()->mutable_pattern()->add_xy(1.0);
  EXPECT_EQ(RoundTrip(odd, &why), DecodeStatus::kInvalidPayload);
  EXPECT_NE(why.find("odd"), std::string::npos) << why;

  v1::Envelope short_pattern = MakeFeatureFrame(1);
  short_pattern.mutable_features()->mutable_pattern()->mutable_xy()->Truncate(6);
  EXPECT_EQ(RoundTrip(short_pattern, &why), DecodeStatus::kInvalidPayload);
  EXPECT_NE(why.find("expected rows*cols = 4"), std::string::npos) << why;

  v1::Envelope bad_index = MakeFeatureFrame(1);
  for (int i = 0; i < 4; ++i) bad_index.mutable_features()->mutable_pattern()->add_point_index(i == 3 ? 4 : i);
  EXPECT_EQ(RoundTrip(bad_index, &why), DecodeStatus::kInvalidPayload);
  EXPECT_NE(why.find("point index 4"), std::string::npos) << why;

  v1::Envelope repeated_index = MakeFeatureFrame(1);
  for (int i = 0; i < 4; ++i) repeated_index.mutable_features()->mutable_pattern()->add_point_index(i == 3 ? 1 : i);
  EXPECT_EQ(RoundTrip(repeated_index, &why), DecodeStatus::kInvalidPayload);
  EXPECT_NE(why.find("point index 1 appears more than once"), std::string::npos) << why;
  v1::Envelope partial = MakeFeatureFrame(1);  // the same indices in another order, each once: valid
  for (int i : {3, 0, 2, 1}) partial.mutable_features()->mutable_pattern()->add_point_index(i);
  EXPECT_EQ(RoundTrip(partial, &why), DecodeStatus::kOk) << why;

  for (double q : {-0.01, 1.01}) {
    v1::Envelope bad_quality = MakeFeatureFrame(1);
    bad_quality.mutable_features()->mutable_markers(0)->set_quality(q);
    EXPECT_EQ(RoundTrip(bad_quality, &why), DecodeStatus::kInvalidPayload) << q;
    EXPECT_NE(why.find("marker 0 quality"), std::string::npos) << why;
  }
  v1::Envelope edge_quality = MakeFeatureFrame(1);
  edge_quality.mutable_features()->mutable_markers(0)->set_quality(1.0);
  EXPECT_EQ(RoundTrip(edge_quality, &why), DecodeStatus::kOk) << why;

  v1::Envelope no_kind;
  FillHeader("w0", 1, 1, 1, no_kind.mutable_header());
  no_kind.mutable_command()->set_command_id(5);
  EXPECT_EQ(RoundTrip(no_kind, &why), DecodeStatus::kInvalidPayload);

  v1::Envelope thresholds;
  FillHeader("w0", 1, 1, 1, thresholds.mutable_header());
  thresholds.mutable_command()->mutable_set_thresholds()->set_min_marker_area_px(50);
  thresholds.mutable_command()->mutable_set_thresholds()->set_max_marker_area_px(10);
  EXPECT_EQ(RoundTrip(thresholds, &why), DecodeStatus::kInvalidPayload);

  // Found by the CI fuzz run: a hello's uptime_s was not checked, so a NaN was accepted and no longer equal to
  // itself after a round trip (tests/fuzz/envelope_fuzz.cc). Every double of every payload is checked now.
  for (const bool nan_uptime : {true, false}) {
    v1::Envelope hello;
    FillHeader("w0", 1, 1, 1, hello.mutable_header());
    hello.mutable_hello()->set_nominal_fps(nan_uptime ? 30.0 : std::numeric_limits<double>::infinity());
    hello.mutable_hello()->set_uptime_s(nan_uptime ? std::numeric_limits<double>::quiet_NaN() : 1.5);
    EXPECT_EQ(RoundTrip(hello, &why), DecodeStatus::kInvalidPayload);
    EXPECT_NE(why.find("hello: non-finite nominal_fps or uptime_s"), std::string::npos) << why;
  }
}

TEST(Envelope, RandomBytesNeverCrashAndAreCounted) {
  std::mt19937_64 rng = testing::TestRng();
  std::string valid;
  ASSERT_TRUE(EncodeEnvelope(MakeFeatureFrame(3), &valid));
  WireCounters counters;
  for (int trial = 0; trial < 20000; ++trial) {
    std::string bytes = valid;
    // Flip, truncate or replace: each mutation either still decodes or lands in a status.
    switch (trial % 3) {
      case 0: bytes[rng() % bytes.size()] ^= static_cast<char>(1u << (rng() % 8)); break;
      case 1: bytes.resize(rng() % bytes.size()); break;
      default:
        for (char& c : bytes) c = static_cast<char>(rng());
        break;
    }
    v1::Envelope decoded;
    const DecodeStatus status = DecodeEnvelope(bytes.data(), bytes.size(), &decoded);
    counters.Count(status);
    if (status == DecodeStatus::kOk) {
      EXPECT_EQ(ValidateEnvelope(decoded), DecodeStatus::kOk);
    }
  }
  uint64_t total = 0;
  for (uint64_t n : counters.by_status) total += n;
  EXPECT_EQ(total, 20000u);
  EXPECT_GT(counters.dropped(), 0u);
  EXPECT_NE(counters.Summary().find("dropped"), std::string::npos);
}

// Delivery payloads (docs/wire.md "Delivery"): receipts name a unit run; abandoned ranges are ascending,
// disjoint and below the message's own sequence; a failed ack says why.
TEST(Envelope, DeliveryPayloadsAreValidated) {
  std::string why;
  v1::Envelope receipt;
  FillHeader("host", 9, 1, 1, receipt.mutable_header());
  receipt.mutable_receipt()->set_boot_id(0x1234);
  receipt.mutable_receipt()->set_through_sequence(41);
  EXPECT_EQ(RoundTrip(receipt, &why), DecodeStatus::kOk) << why;
  receipt.mutable_receipt()->set_boot_id(0);
  EXPECT_EQ(RoundTrip(receipt, &why), DecodeStatus::kInvalidPayload);
  EXPECT_NE(why.find("receipt"), std::string::npos) << why;

  v1::Envelope heartbeat;
  FillHeader("w0", 1, 20, 1, heartbeat.mutable_header());
  const auto add = [&heartbeat](uint64_t first, uint64_t last) {
    v1::SequenceRange* r = heartbeat.mutable_heartbeat()->add_abandoned();
    r->set_first(first);
    r->set_last(last);
  };
  add(3, 5);
  add(7, 19);
  EXPECT_EQ(RoundTrip(heartbeat, &why), DecodeStatus::kOk) << why;
  add(19, 19);  // overlaps the previous range
  EXPECT_EQ(RoundTrip(heartbeat, &why), DecodeStatus::kInvalidPayload);
  heartbeat.mutable_heartbeat()->mutable_abandoned()->RemoveLast();
  add(20, 20);  // not below the heartbeat's own sequence
  EXPECT_EQ(RoundTrip(heartbeat, &why), DecodeStatus::kInvalidPayload);
  EXPECT_NE(why.find("abandoned"), std::string::npos) << why;

  v1::Envelope hello;
  FillHeader("w0", 1, 4, 1, hello.mutable_header());
  v1::SequenceRange* backwards = hello.mutable_hello()->add_abandoned();
  backwards->set_first(3);
  backwards->set_last(2);
  EXPECT_EQ(RoundTrip(hello, &why), DecodeStatus::kInvalidPayload);

  v1::Envelope ack;
  FillHeader("w0", 1, 2, 1, ack.mutable_header());
  ack.mutable_ack()->set_command_id(3);
  ack.mutable_ack()->set_ok(false);
  EXPECT_EQ(RoundTrip(ack, &why), DecodeStatus::kInvalidPayload) << "a failed ack without its reason";
  ack.mutable_ack()->set_error("set_mode: mode must be idle, calibration or tracking");
  EXPECT_EQ(RoundTrip(ack, &why), DecodeStatus::kOk) << why;
}

TEST(Envelope, CountersSummaryNamesStatuses) {
  WireCounters counters;
  counters.Count(DecodeStatus::kOk);
  counters.Count(DecodeStatus::kParseError);
  counters.Count(DecodeStatus::kParseError);
  counters.Count(DecodeStatus::kEmptyUnitId);
  EXPECT_EQ(counters.Summary(), "accepted 1, dropped 3 (parse_error 2, empty_unit_id 1)");
}

TEST(Envelope, BootIdsAreNonZeroAndDiffer) {
  const uint64_t a = NewBootId();
  const uint64_t b = NewBootId();
  EXPECT_NE(a, 0u);
  EXPECT_NE(a, b);  // 2^-64 chance of a false failure
}

TEST(Envelope, RealtimeClockIsInTheEpoch) {
  // 2020-01-01 .. 2100-01-01 in ns: a wrong unit (µs, s) or clock (monotonic) falls outside.
  const int64_t now = RealtimeNowNs();
  EXPECT_GT(now, int64_t{1577836800} * 1000000000);
  EXPECT_LT(now, int64_t{4102444800} * 1000000000);
}

}  // namespace
}  // namespace lightcap::wire
