// Soak of the live host (issue 23): 16 units × 30 fps streaming into `lightcap serve` over tcp://127.0.0.1 for
// 10 minutes (LIGHTCAP_SOAK_S overrides), a random unit restarted every 5-25 s (seeded), with real processes.
// Label `soak`: not in the default `ctest --preset native` run; `.ci/run` runs it once after the tests.
//
// Asserted, and printed for docs/performance.md "Soak":
// - messages lost: per unit run, the sequences the unit produced minus those it reports dropped minus those in the
//   log must be 0 (and no sequence twice);
// - host memory: the serve process's RSS (VmRSS, sampled every 5 s) may grow < 10 % after the first minute — the
//   host keeps per run a watermark, per unit 20 s of rig-frame times and 5 s of rate windows: nothing that grows
//   with the session's length but the list of runs;
// - ingest latency: per recorded message, arrival at the host (the log's host_timestamp_ns, taken as each message
//   is read from the socket) minus the unit's send time (header.send_timestamp_ns), one clock on loopback:
//   p99 < 5 ms on the loaded 2-core machine.
#include <random>

#include "host/serve/status.h"
#include "tests/host/serve/serve_fixture.h"

namespace lightcap {
namespace {

using edge::testing::Process;
using namespace std::chrono_literals;
using SoakTest = serve::testing::ServeFixture;

double EnvSeconds(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::stod(v) : fallback;
}

// VmRSS of a process, kB (0 when unreadable).
int64_t RssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      int64_t kb = 0;
      in >> kb;
      return kb;
    }
    in.ignore(1 << 20, '\n');
  }
  return 0;
}

// The messages a stopped unit reports: "messages N produced, D dropped".
std::pair<uint64_t, uint64_t> ProducedAndDropped(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("messages (\\d+) produced, (\\d+) dropped"))) return {0, 0};
  return {std::stoull(m[1].str()), std::stoull(m[2].str())};
}

TEST_F(SoakTest, SixteenUnitsAt30FpsWithRandomRestarts) {
  const int kUnits = 16, kFps = 30;
  const double duration_s = EnvSeconds("LIGHTCAP_SOAK_S", 600);
  const uint32_t seed = 23;
  std::mt19937 rng(seed);
  SCOPED_TRACE("seed " + std::to_string(seed) + ", " + std::to_string(duration_s) + " s");
  MakeStudio(kUnits);
  auto serve = StartServe("tcp://127.0.0.1:*", {"--phase", "probing"});
  std::vector<std::unique_ptr<Process>> units(kUnits);
  std::vector<int> run_of(kUnits, 0);
  const auto unit_name = [](int i) { return "u" + std::to_string(i); };
  for (int i = 0; i < kUnits; ++i) units[i] = StartUnit(unit_name(i), unit_name(i), kFps);
  ASSERT_TRUE(WaitForUnits(kUnits, /*streaming=*/true));

  // Per unit run (by its output file order): produced and dropped, as each run reports at its stop.
  std::map<std::string, std::vector<std::pair<uint64_t, uint64_t>>> reported;
  const auto stop_unit = [&](int i) {
    units[i]->Signal(SIGTERM);
    const std::optional<int> code = units[i]->Wait(30s);
    EXPECT_EQ(code, 0) << units[i]->Output();
    reported[unit_name(i)].push_back(ProducedAndDropped(units[i]->Output()));
  };
  std::vector<std::pair<double, int64_t>> rss;  // (s since start, kB)
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::uniform_real_distribution<double> gap_s(5.0, 25.0);
  std::uniform_int_distribution<int> pick(0, kUnits - 1);
  double next_restart = gap_s(rng), next_sample = 0.0;
  int restarts = 0;
  while (elapsed() < duration_s) {
    if (elapsed() >= next_sample) {
      rss.emplace_back(elapsed(), RssKb(serve->pid()));
      next_sample += 5.0;
    }
    if (elapsed() >= next_restart) {
      const int i = pick(rng);
      stop_unit(i);
      units[i] = StartUnit(unit_name(i), unit_name(i), kFps, ++run_of[i]);
      ++restarts;
      next_restart = elapsed() + gap_s(rng);
    }
    std::this_thread::sleep_for(100ms);
  }
  const nlohmann::json status = Status();
  for (int i = 0; i < kUnits; ++i) stop_unit(i);
  StopServe(*serve);

  // Messages lost: per run, produced − dropped − distinct sequences logged. The runs of a unit are matched in
  // boot order = log order of their first record (each run starts after the previous one stopped).
  const std::vector<v1::SessionRecord> log = Log();
  std::map<std::string, std::vector<uint64_t>> boots;  // unit → boot ids in order of first appearance
  std::map<std::pair<std::string, uint64_t>, std::set<uint64_t>> logged;
  std::map<std::pair<std::string, uint64_t>, uint64_t> records;
  std::vector<double> latency_ms;
  for (const v1::SessionRecord& r : log) {
    if (!r.has_envelope()) continue;
    const v1::Header& h = r.envelope().header();
    const auto key = std::make_pair(h.unit_id(), h.boot_id());
    if (logged.find(key) == logged.end()) boots[h.unit_id()].push_back(h.boot_id());
    logged[key].insert(h.sequence());
    ++records[key];
    latency_ms.push_back(static_cast<double>(r.host_timestamp_ns() - h.send_timestamp_ns()) * 1e-6);
  }
  uint64_t produced_total = 0, dropped_total = 0, lost_total = 0;
  for (int i = 0; i < kUnits; ++i) {
    const std::string u = unit_name(i);
    ASSERT_EQ(boots[u].size(), reported[u].size()) << u << ": runs in the log vs runs started";
    for (size_t k = 0; k < boots[u].size(); ++k) {
      const auto key = std::make_pair(u, boots[u][k]);
      const auto [produced, dropped] = reported[u][k];
      const uint64_t in_log = logged[key].size();
      EXPECT_EQ(records[key], in_log) << u << " run " << k << ": a sequence recorded twice";
      const int64_t lost = static_cast<int64_t>(produced) - static_cast<int64_t>(dropped) - static_cast<int64_t>(in_log);
      EXPECT_EQ(lost, 0) << u << " run " << k << ": produced " << produced << ", dropped " << dropped << ", logged "
                         << in_log;
      produced_total += produced;
      dropped_total += dropped;
      lost_total += static_cast<uint64_t>(std::max<int64_t>(0, lost));
    }
  }
  // Host memory after the first minute (or after the first sixth of a shorter run).
  const double settle_s = std::min(60.0, duration_s / 6);
  int64_t rss_settled = 0, rss_max = 0;
  for (const auto& [t, kb] : rss) {
    if (t < settle_s) continue;
    if (rss_settled == 0) rss_settled = kb;
    rss_max = std::max(rss_max, kb);
  }
  ASSERT_GT(rss_settled, 0);
  const double growth = static_cast<double>(rss_max - rss_settled) / static_cast<double>(rss_settled);
  std::sort(latency_ms.begin(), latency_ms.end());
  const auto quantile = [&](double q) { return latency_ms[static_cast<size_t>(q * (latency_ms.size() - 1))]; };
  ASSERT_FALSE(latency_ms.empty());
  std::printf("soak: %d units x %d fps for %.0f s, %d restarts (seed %u): %llu messages produced, %llu dropped by "
              "the units, %llu lost; host RSS %lld kB at %.0f s, max %lld kB after (growth %.1f %%), first sample "
              "%lld kB; ingest latency p50 %.3f ms, p99 %.3f ms, p99.9 %.3f ms, max %.1f ms over %zu messages; "
              "status: %s\n",
              kUnits, kFps, duration_s, restarts, seed, static_cast<unsigned long long>(produced_total),
              static_cast<unsigned long long>(dropped_total), static_cast<unsigned long long>(lost_total),
              static_cast<long long>(rss_settled), settle_s, static_cast<long long>(rss_max), 100 * growth,
              static_cast<long long>(rss.front().second), quantile(0.5), quantile(0.99), quantile(0.999),
              latency_ms.back(), latency_ms.size(), serve::StatusLine(status).c_str());
  EXPECT_EQ(lost_total, 0u);
  EXPECT_LT(growth, 0.10) << "host RSS grew from " << rss_settled << " kB to " << rss_max << " kB";
  EXPECT_LT(quantile(0.99), 5.0) << "p99 ingest latency";
  EXPECT_EQ(status["malformed"], 0) << status.dump(2);
  EXPECT_GE(restarts, static_cast<int>(duration_s / 25) - 1);
}

}  // namespace
}  // namespace lightcap
