// Ingest of the live host (issue 8): `lightcap serve`'s own server (serve::RunServer, plaintext, session log on
// /dev/shm when present) fed by N in-process DEALER "units" over tcp://127.0.0.1, each sending M FeatureFrames
// (5 markers, ~200 bytes) as fast as ZeroMQ takes them, until the host's receipts cover everything.
// Baseline in the same binary: a bare ROUTER that only receives and counts the same messages (no decode, no
// dedupe, no log, no receipts) — the ratio is what the full service keeps of raw ZeroMQ throughput.
//
// Counters: msgs_per_s; latency_p50_ms / latency_p99_ms = log record host time − header send time (the added
// latency of transport + decode + write(2)), at full load and in the paced case (N units × 1000 msg/s).
#include <benchmark/benchmark.h>
#include <zmq.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/session/session_log.h"
#include "common/wire/envelope.h"
#include "host/serve/server.h"

namespace lightcap::serve {
namespace {

constexpr int kMessagesPerUnit = 20000;

std::filesystem::path ScratchRoot() {
  const std::filesystem::path shm = "/dev/shm";
  return (std::filesystem::exists(shm) ? shm : std::filesystem::temp_directory_path()) / "lightcap-ingest-bench";
}

std::string StudioYaml(int units) {
  std::string y = "format: lightcap.studio/1\nname: bench\n"
                  "pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.1, circle_diameter_m: 0.07}\n"
                  "cameras:\n";
  for (int i = 0; i < units; ++i)
    y += "  - {id: w" + std::to_string(i) + ", role: witness, unit_id: u" + std::to_string(i) +
         ", intrinsics: {model: pinhole_brown_conrady, image_width: 1920, image_height: 1080}}\n";
  return y;
}

// One simulated unit: sends `count` FeatureFrames (paced at `rate` msg/s, 0 = flat out), then waits for the
// receipt of the last one (`wait_receipt`; the bare baseline sends no receipts).
void Unit(void* context, const std::string& endpoint, int index, int count, double rate, bool wait_receipt) {
  void* s = zmq_socket(context, ZMQ_DEALER);
  const std::string id = "u" + std::to_string(index);
  int hwm = 0, linger = 1000;
  zmq_setsockopt(s, ZMQ_ROUTING_ID, id.data(), id.size());
  zmq_setsockopt(s, ZMQ_SNDHWM, &hwm, sizeof hwm);
  zmq_setsockopt(s, ZMQ_LINGER, &linger, sizeof linger);
  zmq_connect(s, endpoint.c_str());
  const uint64_t boot = wire::NewBootId();
  v1::Envelope e;
  for (int m = 0; m < 5; ++m) {
    v1::MarkerDetection* d = e.mutable_features()->add_markers();
    d->set_color_class(m % 2 ? "red" : "green");
    d->set_x(100.25 + m);
    d->set_y(200.5 + m);
    d->set_area_px(120);
    d->set_quality(0.9);
    d->set_sigma_px(0.03);
  }
  e.mutable_features()->set_frame_index(0);
  std::string bytes;
  const auto start = std::chrono::steady_clock::now();
  for (int n = 1; n <= count; ++n) {
    if (rate > 0) std::this_thread::sleep_until(start + std::chrono::nanoseconds(static_cast<int64_t>(n * 1e9 / rate)));
    e.mutable_features()->set_frame_index(n);
    wire::FillHeader(id, boot, static_cast<uint64_t>(n), wire::RealtimeNowNs(), e.mutable_header());
    wire::EncodeEnvelope(e, &bytes);
    zmq_send(s, bytes.data(), bytes.size(), 0);
  }
  if (wait_receipt) {
    for (;;) {
      zmq_msg_t msg;
      zmq_msg_init(&msg);
      if (zmq_msg_recv(&msg, s, 0) < 0) break;
      v1::Envelope r;
      const bool done = wire::DecodeEnvelope(zmq_msg_data(&msg), zmq_msg_size(&msg), &r) == wire::DecodeStatus::kOk &&
                        r.has_receipt() && r.receipt().boot_id() == boot &&
                        r.receipt().through_sequence() == static_cast<uint64_t>(count);
      zmq_msg_close(&msg);
      if (done) break;
    }
  }
  zmq_close(s);
}

// Host time − send time of every recorded FeatureFrame, ms, sorted.
std::vector<double> Latencies(const std::filesystem::path& log) {
  session::SessionLogReader reader(std::vector<std::filesystem::path>{log});
  v1::SessionRecord r;
  std::vector<double> ms;
  while (reader.Next(&r))
    if (r.has_envelope() && r.envelope().has_features())
      ms.push_back(static_cast<double>(r.host_timestamp_ns() - r.envelope().header().send_timestamp_ns()) * 1e-6);
  std::sort(ms.begin(), ms.end());
  return ms;
}

void RunServe(benchmark::State& state, double rate_per_unit, int count) {
  const int units = static_cast<int>(state.range(0));
  uint64_t total = 0;
  std::vector<double> latencies;
  for (auto _ : state) {
    state.PauseTiming();
    const std::filesystem::path dir = ScratchRoot() / "serve";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "studio.yaml") << StudioYaml(units);
    ServeOptions o;
    o.session_dir = dir / "session";
    o.studio_yaml = dir / "studio.yaml";
    o.bind = "tcp://127.0.0.1:*";
    o.insecure = true;
    o.status_interval_s = 0;
    std::atomic<bool> stop{false};
    std::thread server([&] { RunServer(o, stop); });
    while (!std::filesystem::exists(o.session_dir / "serve.json")) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::ifstream in(o.session_dir / "serve.json");
    const std::string endpoint = nlohmann::json::parse(in)["data_endpoint"];
    void* context = zmq_ctx_new();
    state.ResumeTiming();
    std::vector<std::thread> threads;
    for (int u = 0; u < units; ++u) threads.emplace_back(Unit, context, endpoint, u, count, rate_per_unit, true);
    for (std::thread& t : threads) t.join();
    state.PauseTiming();
    zmq_ctx_term(context);
    stop = true;
    server.join();
    latencies = Latencies(o.session_dir / "log/features.lclog");
    total += static_cast<uint64_t>(units) * static_cast<uint64_t>(count);
    state.ResumeTiming();
  }
  state.counters["msgs_per_s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
  if (!latencies.empty()) {
    state.counters["latency_p50_ms"] = latencies[latencies.size() / 2];
    state.counters["latency_p99_ms"] = latencies[latencies.size() * 99 / 100];
  }
  state.counters["recorded"] = static_cast<double>(latencies.size());
}

void BM_Serve(benchmark::State& state) { RunServe(state, 0.0, kMessagesPerUnit); }
void BM_ServePaced1000PerUnit(benchmark::State& state) { RunServe(state, 1000.0, 2000); }

// The baseline: a ROUTER that receives and counts, nothing else.
void BM_BareRouterBaseline(benchmark::State& state) {
  const int units = static_cast<int>(state.range(0));
  uint64_t total = 0;
  for (auto _ : state) {
    void* context = zmq_ctx_new();
    void* router = zmq_socket(context, ZMQ_ROUTER);
    int hwm = 0;
    zmq_setsockopt(router, ZMQ_RCVHWM, &hwm, sizeof hwm);
    zmq_bind(router, "tcp://127.0.0.1:*");
    char endpoint[256];
    size_t size = sizeof endpoint;
    zmq_getsockopt(router, ZMQ_LAST_ENDPOINT, endpoint, &size);
    std::vector<std::thread> threads;
    for (int u = 0; u < units; ++u) threads.emplace_back(Unit, context, std::string(endpoint), u, kMessagesPerUnit, 0.0, false);
    const int64_t expected = static_cast<int64_t>(units) * kMessagesPerUnit;
    for (int64_t n = 0; n < expected;) {
      zmq_msg_t id, body;
      zmq_msg_init(&id);
      zmq_msg_init(&body);
      zmq_msg_recv(&id, router, 0);
      zmq_msg_recv(&body, router, 0);
      n += zmq_msg_size(&body) > 0;
      benchmark::DoNotOptimize(zmq_msg_data(&body));
      zmq_msg_close(&id);
      zmq_msg_close(&body);
    }
    for (std::thread& t : threads) t.join();
    zmq_close(router);
    zmq_ctx_term(context);
    total += static_cast<uint64_t>(expected);
  }
  state.counters["msgs_per_s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_BareRouterBaseline)->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_Serve)->Arg(1)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_ServePaced1000PerUnit)->Arg(8)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace lightcap::serve
