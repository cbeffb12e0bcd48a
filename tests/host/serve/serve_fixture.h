// The fixture of the live host's process tests (serve_process_test, late_unit_test, soak_test): a studio of
// witness units with CURVE keys, `lightcap serve` and `lightcap-edge` processes over tcp://127.0.0.1, ctl, the
// recorded log, and waits on the host's status (conditions, never sleeps).
#pragma once

#include <signal.h>

#include <gtest/gtest.h>

#include <algorithm>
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
#include "tests/testing/test_support.h"

namespace lightcap::serve::testing {

using edge::testing::Process;
using namespace std::chrono_literals;

inline const std::string kCli = LIGHTCAP_CLI_PATH;

class ServeFixture : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = lightcap::testing::ScratchDir(); }

  // A studio with `n` witness units u0..u{n-1}, keys in dir_, plus an unlisted key "stranger".
  void MakeStudio(int n) {
    edge::testing::WriteKeypair(dir_, "host");
    edge::testing::WriteKeypair(dir_, "stranger");
    std::string yaml = "format: lightcap.studio/1\nname: test\n"
                       "pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.1, circle_diameter_m: 0.07}\n"
                       "cameras:\n";
    for (int i = 0; i < n; ++i) {
      const std::string u = "u" + std::to_string(i);
      const std::string key = edge::testing::WriteKeypair(dir_, u).public_z85;
      yaml += "  - id: w" + std::to_string(i) + "\n    role: witness\n    unit_id: " + u +
              "\n    curve_public_key: \"" + key +
              "\"\n    intrinsics: {model: pinhole_brown_conrady, image_width: 320, image_height: 240}\n";
    }
    std::ofstream(dir_ / "studio.yaml") << yaml;
  }

  std::unique_ptr<Process> StartServe(const std::string& bind, const std::vector<std::string>& extra = {},
                                      int run = 0) {
    std::filesystem::remove(session() / "serve.json");
    std::vector<std::string> args{"serve", "--session", session().string(), "--studio", (dir_ / "studio.yaml").string(),
                                  "--key", (dir_ / "host.key").string(), "--bind", bind, "--status-interval", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto p = std::make_unique<Process>(kCli, args, dir_ / ("serve" + std::to_string(run) + ".out"));
    for (int i = 0; i < 500 && !std::filesystem::exists(session() / "serve.json"); ++i) std::this_thread::sleep_for(10ms);
    EXPECT_TRUE(std::filesystem::exists(session() / "serve.json")) << p->Output();
    std::ifstream in(session() / "serve.json");
    endpoint_ = nlohmann::json::parse(in)["data_endpoint"].get<std::string>();
    return p;
  }

  std::unique_ptr<Process> StartUnit(const std::string& unit, const std::string& key, int fps, int run = 0) {
    const std::filesystem::path config = dir_ / (unit + "_" + std::to_string(run) + ".yaml");
    std::ofstream(config) << "format: lightcap.edge/1\nunit_id: " << unit << "\ncamera_id: w" << unit.substr(1)
                          << "\nmode: idle\nsource: {kind: pattern, width: 320, height: 240, fps: " << fps
                          << "}\nhost:\n  endpoint: " << endpoint_ << "\n  curve:\n" << edge::testing::CurveYaml(key, "host")
                          << "delivery: {drain_timeout_s: 5}\n";
    return std::make_unique<Process>(edge::testing::EdgeBinary(), std::vector<std::string>{"--config", config.string()},
                                     dir_ / (unit + "_" + std::to_string(run) + ".out"));
  }

  std::string Ctl(const std::string& args) {
    const lightcap::testing::CommandResult r = lightcap::testing::RunCommand(kCli + " ctl " + session().string() + " " + args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
  }

  // Stops the unit with SIGTERM (it drains) and returns the number of messages it produced.
  static uint64_t StopUnit(Process& unit) {
    unit.Signal(SIGTERM);
    const std::optional<int> code = unit.Wait(20s);
    EXPECT_EQ(code, 0) << unit.Output();
    std::smatch m;
    const std::string out = unit.Output();
    EXPECT_TRUE(std::regex_search(out, m, std::regex("messages (\\d+) produced, (\\d+) dropped"))) << out;
    EXPECT_EQ(m.size() > 2 ? m[2].str() : "", "0") << out;
    return m.size() > 1 ? std::stoull(m[1].str()) : 0;
  }

  void StopServe(Process& serve) {
    Ctl("stop");
    EXPECT_EQ(serve.Wait(20s), 0) << serve.Output();
  }

  std::vector<v1::SessionRecord> Log() const {
    session::SessionLogReader reader(std::vector<std::filesystem::path>{session() / "log/features.lclog"});
    std::vector<v1::SessionRecord> records;
    v1::SessionRecord r;
    while (reader.Next(&r)) records.push_back(r);
    EXPECT_EQ(reader.corrupt_records(), 0u);
    EXPECT_EQ(reader.undecodable(), 0u);
    return records;
  }

  // Per (unit, boot): every sequence in the log, in log order.
  static std::map<std::pair<std::string, uint64_t>, std::vector<uint64_t>> Runs(const std::vector<v1::SessionRecord>& log) {
    std::map<std::pair<std::string, uint64_t>, std::vector<uint64_t>> runs;
    for (const v1::SessionRecord& r : log)
      if (r.has_envelope())
        runs[{r.envelope().header().unit_id(), r.envelope().header().boot_id()}].push_back(r.envelope().header().sequence());
    return runs;
  }

  // The run's sequences are exactly 1..n, each once.
  static void ExpectExactly(std::vector<uint64_t> seqs, uint64_t n, const std::string& what) {
    std::sort(seqs.begin(), seqs.end());
    EXPECT_EQ(seqs.size(), n) << what << ": records (duplicates or losses)";
    EXPECT_EQ(std::adjacent_find(seqs.begin(), seqs.end()), seqs.end()) << what << ": a duplicate was recorded";
    EXPECT_EQ(seqs.empty() ? 0 : seqs.back(), n) << what;
    std::set<uint64_t> distinct(seqs.begin(), seqs.end());
    EXPECT_EQ(distinct.size(), n) << what << ": " << (n - distinct.size()) << " sequences lost";
  }

  nlohmann::json Status() {
    return nlohmann::json::parse(Ctl("status --json"));
  }

  // Polls the status (≤ 15 s) until `done(status)`; a failure naming `what` when it never is.
  bool WaitForStatus(const std::function<bool(const nlohmann::json&)>& done, const std::string& what) {
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    nlohmann::json s;
    while (std::chrono::steady_clock::now() < deadline) {
      s = Status();
      if (done(s)) return true;
      std::this_thread::sleep_for(50ms);
    }
    ADD_FAILURE() << "waited 15 s for " << what << ": " << s.dump(2);
    return false;
  }

  // Waits until `n` units are live — and, with `streaming`, have sent FeatureFrames.
  bool WaitForUnits(int n, bool streaming) {
    return WaitForStatus(
        [&](const nlohmann::json& s) {
          int ready = 0;
          for (const auto& u : s["units"])
            ready += u["live"].get<bool>() && (!streaming || u["feature_frames"].get<uint64_t>() > 0);
          return ready == n;
        },
        std::to_string(n) + (streaming ? " units streaming" : " units live"));
  }

  std::filesystem::path session() const { return dir_ / "session"; }
  std::filesystem::path dir_;
  std::string endpoint_;
};


}  // namespace lightcap::serve::testing
