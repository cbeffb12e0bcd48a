// serve::Watermark and serve::Ingest: the host's delivery rules (docs/wire.md "Delivery") without a network.
#include "host/serve/ingest.h"

#include <gtest/gtest.h>

#include "common/session/session_log.h"
#include "common/wire/envelope.h"
#include "tests/testing/test_support.h"

namespace lightcap::serve {
namespace {

TEST(Watermark, SettlesInAndOutOfOrderAndCountsDuplicates) {
  Watermark w;
  EXPECT_TRUE(w.Settle(1));
  EXPECT_TRUE(w.Settle(3));
  EXPECT_TRUE(w.Settle(5));
  EXPECT_EQ(w.through(), 1u);
  EXPECT_EQ(w.highest(), 5u);
  EXPECT_EQ(w.missing(), 2u);  // 2 and 4
  EXPECT_FALSE(w.Settle(3));
  EXPECT_FALSE(w.Settle(1));
  EXPECT_TRUE(w.Settle(2));
  EXPECT_EQ(w.through(), 3u);
  EXPECT_TRUE(w.Settle(4));
  EXPECT_EQ(w.through(), 5u);
  EXPECT_EQ(w.missing(), 0u);
}

TEST(Watermark, AbandonedRangesMergeAndCountOnlyWhatIsNew) {
  Watermark w;
  EXPECT_TRUE(w.Settle(1));
  EXPECT_TRUE(w.Settle(7));
  // 2..10 abandoned: 7 was received, so 8 of the 9 are new (the lost ones).
  EXPECT_EQ(w.SettleRange(2, 10), 8u);
  EXPECT_EQ(w.through(), 10u);
  EXPECT_EQ(w.SettleRange(1, 10), 0u);
  // A hostile range costs nothing like its length.
  EXPECT_EQ(w.SettleRange(20, 1'000'000'000'000ull), 1'000'000'000'000ull - 19);
  EXPECT_EQ(w.through(), 10u);
  EXPECT_EQ(w.missing(), 9u);  // 11..19
  EXPECT_TRUE(w.IsSettled(123456789));
  EXPECT_FALSE(w.IsSettled(15));
}

Studio TwoUnitStudio() {
  Studio s;
  s.name = "t";
  for (int i = 0; i < 2; ++i) {
    StudioCamera c;
    c.id = "w" + std::to_string(i);
    c.role = CameraRole::kWitness;
    c.unit_id = "edge-w" + std::to_string(i);
    c.curve_public_key = std::string(39, 'a') + static_cast<char>('0' + i);
    s.cameras.push_back(c);
  }
  return s;
}

std::string Message(const std::string& unit, uint64_t boot, uint64_t seq, bool hello = false) {
  v1::Envelope e;
  if (hello) {
    e.mutable_hello()->set_camera_id("w" + unit.substr(unit.size() - 1));
  } else {
    v1::MarkerDetection* m = e.mutable_features()->add_markers();
    m->set_color_class("red");
    m->set_x(100.5);
    m->set_y(200.25);
    m->set_area_px(30);
  }
  wire::FillHeader(unit, boot, seq, 1700000000000000000 + static_cast<int64_t>(seq), e.mutable_header());
  std::string bytes;
  EXPECT_TRUE(wire::EncodeEnvelope(e, &bytes));
  return bytes;
}

TEST(Ingest, RecordsNewMessagesOnceWithTheirBytesAndTime) {
  const std::filesystem::path dir = testing::ScratchDir();
  const Studio studio = TwoUnitStudio();
  const std::string key0 = studio.cameras[0].curve_public_key;
  {
    session::SessionLogWriter log(dir / "log.lclog");
    Ingest ingest(studio, &log, true);
    const std::string m1 = Message("edge-w0", 7, 1, true), m2 = Message("edge-w0", 7, 2);
    EXPECT_EQ(ingest.OnMessage(m1.data(), m1.size(), key0, "r0", 1000).outcome, IngestOutcome::kRecorded);
    EXPECT_EQ(ingest.OnMessage(m2.data(), m2.size(), key0, "r0", 1001).outcome, IngestOutcome::kRecorded);
    EXPECT_EQ(ingest.OnMessage(m2.data(), m2.size(), key0, "r0", 1002).outcome, IngestOutcome::kDuplicate);
    // The right unit id with another unit's key, an unknown key, garbage: none is recorded.
    const std::string other = Message("edge-w1", 9, 1);
    EXPECT_EQ(ingest.OnMessage(other.data(), other.size(), key0, "r1", 1003).outcome, IngestOutcome::kUnauthorized);
    EXPECT_EQ(ingest.OnMessage(other.data(), other.size(), "", "r1", 1003).outcome, IngestOutcome::kUnauthorized);
    const IngestResult bad = ingest.OnMessage("\xff\x01garbage", 9, key0, "r0", 1004);
    EXPECT_EQ(bad.outcome, IngestOutcome::kMalformed);
    EXPECT_EQ(bad.status, wire::DecodeStatus::kParseError);
    EXPECT_EQ(ingest.recorded(), 2u);
    EXPECT_EQ(ingest.duplicates(), 1u);
    EXPECT_EQ(ingest.unauthorized(), 2u);
    EXPECT_EQ(ingest.wire_counters().dropped(), 1u);
    // Receipts: after the hello at once, then only when `through` moved.
    std::vector<ReceiptDue> due = ingest.TakeReceipts(false);
    ASSERT_EQ(due.size(), 1u);
    EXPECT_EQ(due[0].through, 2u);
    EXPECT_EQ(due[0].routing_id, "r0");
    EXPECT_TRUE(ingest.TakeReceipts(true).empty());
    ingest.Flush();
    EXPECT_EQ(log.records_written(), 2u);
    log.Close();
  }
  // The hand-framed records parse as SessionRecords holding exactly the envelopes sent, stamped on arrival.
  session::SessionLogReader reader(std::vector<std::filesystem::path>{dir / "log.lclog"});
  v1::SessionRecord r;
  ASSERT_TRUE(reader.Next(&r));
  EXPECT_EQ(r.host_timestamp_ns(), 1000);
  EXPECT_TRUE(r.envelope().has_hello());
  ASSERT_TRUE(reader.Next(&r));
  EXPECT_EQ(r.host_timestamp_ns(), 1001);
  EXPECT_EQ(r.envelope().header().sequence(), 2u);
  EXPECT_DOUBLE_EQ(r.envelope().features().markers(0).y(), 200.25);
  EXPECT_FALSE(reader.Next(&r));
  EXPECT_EQ(reader.undecodable(), 0u);
}

TEST(Ingest, ResumeFromTheLogRecordsNoDuplicateAndTracksARestart) {
  const std::filesystem::path dir = testing::ScratchDir();
  const Studio studio = TwoUnitStudio();
  {
    session::SessionLogWriter log(dir / "log.lclog");
    Ingest ingest(studio, &log, false);
    for (uint64_t s = 1; s <= 5; ++s) {
      const std::string m = Message("edge-w0", 7, s, s == 1);
      ASSERT_EQ(ingest.OnMessage(m.data(), m.size(), "", "r0", 1000 + s).outcome, IngestOutcome::kRecorded);
    }
    log.Close();
  }
  // A restarted host: the unit resends 3..6 (4 and 5 unreceipted at the crash); only 6 is new.
  Ingest resumed(studio, nullptr, false);
  session::SessionLogReader reader(std::vector<std::filesystem::path>{dir / "log.lclog"});
  EXPECT_EQ(resumed.Resume(reader), 5u);
  ASSERT_NE(resumed.RunWatermark("edge-w0"), nullptr);
  EXPECT_EQ(resumed.RunWatermark("edge-w0")->through(), 5u);
  int recorded = 0;
  for (uint64_t s = 3; s <= 6; ++s) {
    const std::string m = Message("edge-w0", 7, s);
    recorded += resumed.OnMessage(m.data(), m.size(), "", "r0", 2000).outcome == IngestOutcome::kRecorded;
  }
  EXPECT_EQ(recorded, 1);
  EXPECT_EQ(resumed.duplicates(), 3u);
  // The unit restarts (new boot id) with 7 never delivered: a restart with one unsettled... none is missing
  // inside the old run (6 was the highest), and the gap is the time between the runs.
  const std::string hello = Message("edge-w0", 8, 1, true);
  EXPECT_EQ(resumed.OnMessage(hello.data(), hello.size(), "", "r0b", 2500).outcome, IngestOutcome::kRecorded);
  const UnitStatus* u = resumed.FindUnit("edge-w0");
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(u->restarts, 1u);
  EXPECT_EQ(u->boot_id, 8u);
  ASSERT_TRUE(u->last_restart_gap_s.has_value());
  EXPECT_DOUBLE_EQ(*u->last_restart_gap_s, 500e-9);
  EXPECT_EQ(u->last_restart_unsettled, 0u);
  EXPECT_EQ(u->through, 1u);
}

TEST(Ingest, AbandonedSequencesAreSettledAndCountedAsLost) {
  Ingest ingest(TwoUnitStudio(), nullptr, false);
  const std::string m1 = Message("edge-w1", 3, 1, true);
  ASSERT_EQ(ingest.OnMessage(m1.data(), m1.size(), "", "r", 1).outcome, IngestOutcome::kRecorded);
  // A heartbeat at sequence 6 says 2..4 were abandoned (a full resend buffer); 5 never arrived either.
  v1::Envelope hb;
  v1::SequenceRange* r = hb.mutable_heartbeat()->add_abandoned();
  r->set_first(2);
  r->set_last(4);
  wire::FillHeader("edge-w1", 3, 6, 0, hb.mutable_header());
  std::string bytes;
  ASSERT_TRUE(wire::EncodeEnvelope(hb, &bytes));
  ASSERT_EQ(ingest.OnMessage(bytes.data(), bytes.size(), "", "r", 2).outcome, IngestOutcome::kRecorded);
  const UnitStatus* u = ingest.FindUnit("edge-w1");
  ASSERT_NE(u, nullptr);
  EXPECT_EQ(u->abandoned_lost, 3u);
  EXPECT_EQ(u->through, 4u);
  EXPECT_EQ(u->missing, 1u);  // 5: still expected
}

}  // namespace
}  // namespace lightcap::serve
