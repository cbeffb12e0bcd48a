// lightcap serve with real lightcap-edge processes over tcp://127.0.0.1 (issue 8, "Reliability tests"): zero loss
// at 8 units × 60 fps, kill -9 of the host and restart, a restarted unit, a refused key, phases and captures.
//
// "No loss" is checked exactly: every unit prints how many messages it produced (hello, heartbeats, acks,
// features); the session log must hold each of that unit run's sequences 1..N exactly once.
#include <signal.h>

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/session/session_log.h"
#include "common/wire/envelope.h"
#include "tests/edge/edge_process.h"
#include "tests/host/serve/serve_fixture.h"
#include "tests/testing/test_support.h"

namespace lightcap {
namespace {

using edge::testing::Process;
using namespace std::chrono_literals;
using ServeTest = serve::testing::ServeFixture;

TEST_F(ServeTest, EightUnitsAt60FpsLoseNothing) {
  MakeStudio(8);
  auto serve = StartServe("tcp://127.0.0.1:*", {"--phase", "probing"});
  std::vector<std::unique_ptr<Process>> units;
  for (int i = 0; i < 8; ++i) units.push_back(StartUnit("u" + std::to_string(i), "u" + std::to_string(i), 60));
  // The measured window starts once every unit streams FeatureFrames: start-up (process launch, CURVE handshake,
  // the first hello) takes 1-3 s on a loaded 2-core machine and is not what this test measures.
  ASSERT_TRUE(WaitForUnits(8, /*streaming=*/true));
  std::this_thread::sleep_for(5s);
  const nlohmann::json live = Status();
  EXPECT_EQ(live["units_live"], 8) << live.dump(2);
  std::map<std::string, uint64_t> produced;
  for (int i = 0; i < 8; ++i) produced["u" + std::to_string(i)] = StopUnit(*units[i]);
  StopServe(*serve);
  const std::vector<v1::SessionRecord> log = Log();
  const auto runs = Runs(log);
  ASSERT_EQ(runs.size(), 8u);
  for (const auto& [key, seqs] : runs) ExpectExactly(seqs, produced[key.first], key.first);
  // And the rate held: each unit's FeatureFrames span their capture times at ≥ 95 % of 60 fps (the pattern source
  // paces itself; frame_info costs nothing), over ≥ 4 s of the 5 s window after all units stream (the stop's drain
  // and the 50 ms polling granularity take at most a few hundred ms of it).
  std::map<std::string, std::vector<int64_t>> times;
  for (const v1::SessionRecord& r : log)
    if (r.has_envelope() && r.envelope().has_features())
      times[r.envelope().header().unit_id()].push_back(r.envelope().header().capture_timestamp_ns());
  ASSERT_EQ(times.size(), 8u);
  for (const auto& [unit, t] : times) {
    const double span_s = static_cast<double>(t.back() - t.front()) * 1e-9;
    EXPECT_GE(span_s, 4.0) << unit;
    EXPECT_GE(static_cast<double>(t.size() - 1) / span_s, 57.0) << unit << ": " << t.size() << " frames in " << span_s << " s";
  }
}

TEST_F(ServeTest, HostKilledAndRestartedLosesNoCompleteRecord) {
  MakeStudio(3);
  auto serve = StartServe("tcp://127.0.0.1:*", {"--phase", "probing"});
  const std::string bind = endpoint_;  // the restarted host binds the same port
  std::vector<std::unique_ptr<Process>> units;
  for (int i = 0; i < 3; ++i) units.push_back(StartUnit("u" + std::to_string(i), "u" + std::to_string(i), 60));
  std::this_thread::sleep_for(2s);
  serve->Signal(SIGKILL);
  serve->Wait(5s);
  std::this_thread::sleep_for(1s);  // the units keep producing into their resend buffers
  auto restarted = StartServe(bind, {}, 1);
  std::this_thread::sleep_for(2s);
  std::map<std::string, uint64_t> produced;
  for (int i = 0; i < 3; ++i) produced["u" + std::to_string(i)] = StopUnit(*units[i]);
  StopServe(*restarted);
  EXPECT_NE(restarted->Output().find("serve: resumed"), std::string::npos) << restarted->Output();
  const auto runs = Runs(Log());
  ASSERT_EQ(runs.size(), 3u);
  for (const auto& [key, seqs] : runs) ExpectExactly(seqs, produced[key.first], key.first);
  // The resumed host kept the phase the log left running.
  EXPECT_NE(restarted->Output().find("phase probing"), std::string::npos) << restarted->Output();
}

TEST_F(ServeTest, RestartedUnitReconnectsWithinASecondAndTheGapIsReported) {
  MakeStudio(2);
  auto serve = StartServe("tcp://127.0.0.1:*", {"--phase", "probing"});
  auto u0 = StartUnit("u0", "u0", 30);
  auto u1 = StartUnit("u1", "u1", 30);
  ASSERT_TRUE(WaitForUnits(2, /*streaming=*/true));
  std::this_thread::sleep_for(500ms);
  u0->Signal(SIGKILL);
  u0->Wait(5s);
  const int64_t restart_ns = wire::RealtimeNowNs();
  auto u0b = StartUnit("u0", "u0", 30, 1);
  // Until the host has seen the new run (the timing is asserted below from the log), then a little streaming.
  EXPECT_TRUE(WaitForStatus(
      [](const nlohmann::json& s) {
        for (const nlohmann::json& u : s["units"])
          if (u["unit_id"] == "u0" && u["restarts"] == 1) return true;
        return false;
      },
      "u0's restart"));
  std::this_thread::sleep_for(500ms);
  const nlohmann::json status = Status();
  StopUnit(*u0b);
  StopUnit(*u1);
  StopServe(*serve);
  const std::vector<v1::SessionRecord> log = Log();
  const auto runs = Runs(log);
  int u0_runs = 0;
  for (const auto& [key, seqs] : runs) u0_runs += key.first == "u0";
  EXPECT_EQ(u0_runs, 2);
  // The restarted unit reconnected within 1 s of its start: its first hello (made once the CURVE handshake with
  // the host completed) says how long after the unit's pipeline started that was, and it reached the host's log.
  // Launching the process (exec, loading libcamera/OpenCV/protobuf) comes before that and depends on the load of
  // the machine, not on lightcap: the whole restart-to-log time is only bounded loosely (3 s, measured 0.3-1.0 s
  // with two busy loops on this 2-core machine).
  const v1::SessionRecord* hello = nullptr;
  for (const v1::SessionRecord& r : log)
    if (r.has_envelope() && r.envelope().has_hello() && r.envelope().header().unit_id() == "u0" &&
        r.host_timestamp_ns() > restart_ns && hello == nullptr)
      hello = &r;
  ASSERT_NE(hello, nullptr);
  EXPECT_GT(hello->envelope().hello().uptime_s(), 0.0);
  EXPECT_LT(hello->envelope().hello().uptime_s(), 1.0) << "reconnect took " << hello->envelope().hello().uptime_s() << " s";
  EXPECT_LT(hello->host_timestamp_ns() - restart_ns, 3'000'000'000)
      << "restart to the first logged hello took " << (hello->host_timestamp_ns() - restart_ns) * 1e-9 << " s";
  // The status reports the restart and the time without the unit.
  nlohmann::json u0_status;
  for (const nlohmann::json& u : status["units"]) if (u["unit_id"] == "u0") u0_status = u;
  EXPECT_EQ(u0_status["restarts"], 1) << status.dump(2);
  ASSERT_TRUE(u0_status.contains("last_restart_gap_s")) << status.dump(2);
  // The gap is the host time from the old run's last record to the new run's first, as the log has them.
  int64_t old_last_ns = 0, new_first_ns = 0;
  for (const v1::SessionRecord& r : log) {
    if (!r.has_envelope() || r.envelope().header().unit_id() != "u0") continue;
    if (r.envelope().header().boot_id() == hello->envelope().header().boot_id()) {
      if (new_first_ns == 0) new_first_ns = r.host_timestamp_ns();
    } else {
      old_last_ns = r.host_timestamp_ns();
    }
  }
  ASSERT_GT(old_last_ns, 0);
  EXPECT_GT(u0_status["last_restart_gap_s"].get<double>(), 0.0);
  EXPECT_NEAR(u0_status["last_restart_gap_s"].get<double>(), static_cast<double>(new_first_ns - old_last_ns) * 1e-9, 1e-6);
  EXPECT_DOUBLE_EQ(u0_status["connected_after_s"].get<double>(), hello->envelope().hello().uptime_s());
}

TEST_F(ServeTest, AUnitWithAWrongKeyIsRefused) {
  MakeStudio(1);
  auto serve = StartServe("tcp://127.0.0.1:*", {"--phase", "probing"});
  auto good = StartUnit("u0", "u0", 30);
  auto stranger = StartUnit("u1", "stranger", 30);  // claims no studio unit's key
  std::this_thread::sleep_for(2s);
  const nlohmann::json status = Status();
  StopUnit(*good);
  stranger->Signal(SIGTERM);
  stranger->Wait(20s);
  StopServe(*serve);
  EXPECT_GE(status["zap_refused"].get<uint64_t>(), 1u) << status.dump(2);
  EXPECT_NE(stranger->Output().find("handshake failures"), std::string::npos);
  EXPECT_EQ(stranger->Output().find("handshake failures 0"), std::string::npos) << stranger->Output();
  for (const v1::SessionRecord& r : Log())
    if (r.has_envelope()) {
      EXPECT_EQ(r.envelope().header().unit_id(), "u0");
    }
  EXPECT_NE(serve->Output().find("not in the studio's allow-list"), std::string::npos) << serve->Output();
}

TEST_F(ServeTest, PhasesDriveTheUnitsAndEndAfterTheirLastFrame) {
  MakeStudio(2);
  auto serve = StartServe("tcp://127.0.0.1:*");  // no phase: units are told to idle
  auto u0 = StartUnit("u0", "u0", 30);
  auto u1 = StartUnit("u1", "u1", 30);
  ASSERT_TRUE(WaitForUnits(2, /*streaming=*/false));  // connected, idle
  std::this_thread::sleep_for(500ms);
  EXPECT_NE(Ctl("phase calibration begin"), "");
  std::this_thread::sleep_for(1500ms);
  const int64_t capture_ns = wire::RealtimeNowNs();
  Ctl("capture --index 0 --time " + std::to_string(capture_ns) + " --file probes/probe_0000.hdr");
  std::this_thread::sleep_for(2s);  // the capture's ±0.5 s window is evaluated 1.5 s after the mark
  const nlohmann::json end = nlohmann::json::parse(Ctl("phase calibration end"));
  EXPECT_EQ(end["units_synced"], 2) << end.dump();
  std::this_thread::sleep_for(1s);
  const nlohmann::json status = Status();
  StopUnit(*u0);
  StopUnit(*u1);
  StopServe(*serve);
  // Log order: features only between the phase records; none before (idle) or after (idle again).
  int state = 0;  // 0 before begin, 1 inside, 2 after end
  int inside = 0, outside = 0, captures = 0;
  for (const v1::SessionRecord& r : Log()) {
    if (r.has_phase()) state = r.phase().begin() ? 1 : 2;
    if (r.has_probe_capture()) {
      ++captures;
      EXPECT_EQ(r.probe_capture().capture_timestamp_ns(), capture_ns);
      EXPECT_EQ(r.probe_capture().image_files(0), "probes/probe_0000.hdr");
    }
    if (r.has_envelope() && r.envelope().has_features()) (state == 1 ? inside : outside)++;
  }
  EXPECT_EQ(state, 2);
  EXPECT_EQ(captures, 1);
  EXPECT_EQ(outside, 0);
  EXPECT_GE(inside, 2 * 30 * 3);  // ≥ 3 s of calibration mode at 30 fps
  ASSERT_EQ(status["captures"].size(), 1u);
  EXPECT_TRUE(status["captures"][0]["evaluated"].get<bool>()) << status.dump(2);
  // Both units streamed frames (the pattern source has no markers, so "the rig in 0 units" — and said so).
  EXPECT_NE(status["captures"][0]["verdict"].get<std::string>().find("WARNING"), std::string::npos);
}

}  // namespace
}  // namespace lightcap
