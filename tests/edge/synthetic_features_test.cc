// The features-level synthetic source (edge.yaml source.level: features): lightcap-edge streams exactly the
// FeatureFrames sim::SimulateFeatures makes for its unit, on the scenario's timeline at `speed`, gated by the mode;
// real processes over tcp://127.0.0.1 (CURVE) against the test receiver, plus the processor and edge.yaml in-process.
#include <signal.h>

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>

#include "common/base/error.h"
#include "common/session/session_folder.h"
#include "common/wire/envelope.h"
#include "edge/config/edge_config.h"
#include "edge/daemon/ready_features_processor.h"
#include "sim/edge_sources/edge_sources.h"
#include "sim/features.h"
#include "sim/scenario.h"
#include "sim/studio_generator.h"
#include "tests/edge/edge_process.h"
#include "tests/testing/test_support.h"

namespace lightcap::edge::testing {
namespace {

using namespace std::chrono_literals;
using google::protobuf::util::MessageDifferencer;

constexpr auto kRunTimeout = 60s;

std::filesystem::path ScenarioFile() { return lightcap::testing::SourceDir() / "sim/scenarios/default.yaml"; }

// What the simulator makes for every unit of the default scenario (message_loss 0, as the source uses it).
struct Simulated {
  int64_t timeline_start_ns = 0;
  std::map<std::string, std::vector<v1::Envelope>> features;  // by header.unit_id, log order
  std::map<std::string, int64_t> clock_offset_ns;             // by header.unit_id
  std::string witness;                                        // a witness camera id; its unit id below
  std::string witness_unit;
};

const Simulated& DefaultScenario() {
  static const Simulated simulated = [] {
    Simulated s;
    sim::Scenario scenario = sim::LoadScenario(ScenarioFile());
    scenario.noise.message_loss = 0.0;
    const sim::GeneratedStudio generated = sim::GenerateStudio(scenario);
    s.timeline_start_ns = generated.timeline.start_ns;
    for (const session::TruthCamera& c : generated.truth.cameras) {
      if (c.role == CameraRole::kWitness) s.clock_offset_ns[c.unit_id] = c.clock_offset_ns;
      if (c.role == CameraRole::kPrincipal) s.clock_offset_ns[std::string(session::kPrincipalPseudoUnitId)] = 0;
      if (c.role == CameraRole::kWitness && s.witness.empty()) {
        s.witness = c.id;
        s.witness_unit = c.unit_id;
      }
    }
    const sim::SimulatedFeatures f = sim::SimulateFeatures(scenario, generated, session::SimulationLevel::kFeatures);
    for (const v1::SessionRecord& r : f.records) {
      if (r.has_envelope() && r.envelope().has_features())
        s.features[r.envelope().header().unit_id()].push_back(r.envelope());
    }
    return s;
  }();
  return simulated;
}

v1::FeatureFrame WithoutDetectTime(v1::FeatureFrame f) {
  f.clear_detect_time_ms();
  return f;
}

// --- the pass-through processor ---

TEST(ReadyFeaturesProcessor, PassesCalibrationFramesThroughAndGatesThePatternInTracking) {
  const std::vector<v1::Envelope>& frames = DefaultScenario().features.at(DefaultScenario().witness_unit);
  ReadyFeaturesProcessor processor;
  ProcessorSettings tracking;
  tracking.mode = v1::MODE_TRACKING;
  tracking.pattern_every_nth_frame = 4;
  ProcessorSettings calibration;
  calibration.mode = v1::MODE_CALIBRATION;
  calibration.pattern_every_nth_frame = 4;
  size_t kept = 0, cleared = 0;
  for (const v1::Envelope& e : frames) {
    Frame frame;
    frame.features = e.features();
    v1::FeatureFrame out;
    std::string why;
    ASSERT_TRUE(processor.Process(frame, calibration, &out, &why)) << why;
    EXPECT_TRUE(MessageDifferencer::Equals(out, e.features())) << "calibration: the frame as produced";
    out.Clear();
    ASSERT_TRUE(processor.Process(frame, tracking, &out, &why)) << why;
    const bool due = e.features().frame_index() % 4 == 0;
    EXPECT_EQ(out.has_pattern(), e.features().has_pattern() && due) << "frame " << e.features().frame_index();
    EXPECT_EQ(out.markers_size(), e.features().markers_size());
    if (e.features().has_pattern()) ++(due ? kept : cleared);
  }
  EXPECT_GT(kept, 0u) << "the scenario should give pattern frames on multiples of 4";
  EXPECT_GT(cleared, 0u) << "and off them";
}

TEST(ReadyFeaturesProcessor, RefusesAFrameWithPixelsOnly) {
  ReadyFeaturesProcessor processor;
  Frame frame;
  frame.AllocatePacked(PixelFormat::kNv12, 64, 48);
  v1::FeatureFrame out;
  std::string why;
  EXPECT_FALSE(processor.Process(frame, ProcessorSettings{}, &out, &why));
  EXPECT_NE(why.find("source.level: features"), std::string::npos) << why;
}

// --- edge.yaml ---

std::string FeaturesYaml(const std::string& source_fields, const std::string& top = "") {
  return "format: lightcap.edge/1\nunit_id: w01\n" + top +
         "source:\n  kind: synthetic\n  scenario: s.yaml\n  camera: w0\n" + source_fields +
         "host:\n  endpoint: tcp://127.0.0.1:7700\n  curve: none\n";
}

EdgeConfig Parse(const std::string& text) { return ParseEdgeConfig(text, "edge.yaml", "/etc/lightcap"); }

TEST(EdgeConfigSyntheticFeatures, ReadsLevelSpeedAndOriginWithDefaults) {
  const EdgeConfig images = Parse(FeaturesYaml(""));
  EXPECT_EQ(images.source.level, SourceLevel::kImages) << "level defaults to images (rendered frames)";
  const EdgeConfig defaults = Parse(FeaturesYaml("  level: features\n"));
  EXPECT_EQ(defaults.source.level, SourceLevel::kFeatures);
  EXPECT_EQ(defaults.source.speed, 1.0);
  EXPECT_EQ(defaults.source.time_origin_ns, 0);
  const EdgeConfig c =
      Parse(FeaturesYaml("  level: features\n  speed: 20\n  time_origin_ns: 1700000000123456789\n  frame_limit: 9\n"));
  EXPECT_EQ(c.source.speed, 20.0);
  EXPECT_EQ(c.source.time_origin_ns, 1700000000123456789) << "64-bit, exact";
  EXPECT_EQ(c.source.frame_limit, 9u);
}

TEST(EdgeConfigSyntheticFeatures, RefusesFieldsOfTheOtherLevelAndADetector) {
  using lightcap::testing::ErrorOf;
  EXPECT_NE(ErrorOf([] { Parse(FeaturesYaml("  speed: 2\n")); })
                .find("edge.yaml:7: source.speed: only with level: "
                      "features"),
            std::string::npos)
      << ErrorOf([] { Parse(FeaturesYaml("  speed: 2\n")); });
  EXPECT_NE(ErrorOf([] { Parse(FeaturesYaml("  level: features\n  fps: 5\n")); })
                .find("source.fps: only with level: "
                      "images"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { Parse(FeaturesYaml("  level: features\n  speed: 0\n")); }).find("source.speed"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              Parse(FeaturesYaml("  level: features\n  time_origin_ns: -5\n"));
            }).find("source.time_origin_ns: expected an integer >= 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { Parse(FeaturesYaml("  level: pixels\n")); }).find("source.level"), std::string::npos);
  EXPECT_NE(ErrorOf([] {
              Parse(FeaturesYaml("  level: features\n", "processor: detector\ndetector:\n  studio: s.yaml\n"));
            }).find("processor: must be frame_info"),
            std::string::npos);
}

TEST(EdgeConfigSyntheticFeatures, ReadsAnOriginFileInsteadOfAnOrigin) {
  using lightcap::testing::ErrorOf;
  const EdgeConfig c = Parse(FeaturesYaml("  level: features\n  time_origin_file: /tmp/origin\n"));
  EXPECT_EQ(c.source.time_origin_file, "/tmp/origin");
  EXPECT_EQ(c.source.time_origin_ns, 0);
  EXPECT_NE(ErrorOf([] {
              Parse(FeaturesYaml("  level: features\n  time_origin_ns: 5\n  time_origin_file: /tmp/o\n"));
            }).find("source.time_origin_file: give time_origin_ns or time_origin_file, not both"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { Parse(FeaturesYaml("  time_origin_file: /tmp/o\n")); })
                .find("source.time_origin_file: only with level: features"),
            std::string::npos);
}

// The start handshake's unit side (lightcap demo): with time_origin_file the source hands out nothing until the
// file exists, then paces from the origin in it; a file with anything else is an error naming it.
TEST(SyntheticFeaturesSource, WaitsForItsOriginFile) {
  sim::RegisterEdgeSources();
  const std::filesystem::path dir = lightcap::testing::ScratchDir();
  SourceConfig config;
  config.kind = SourceKind::kSynthetic;
  config.level = SourceLevel::kFeatures;
  config.scenario = ScenarioFile().string();
  config.camera = "w0";
  config.speed = 1.0;
  config.time_origin_file = (dir / "origin").string();
  std::string why;
  std::unique_ptr<FrameSource> source = sim::OpenSyntheticSource(config, &why);
  ASSERT_NE(source, nullptr) << why;
  ASSERT_TRUE(source->Start(&why)) << why;
  Frame frame;
  for (int i = 0; i < 3; ++i) EXPECT_EQ(source->Next(&frame, 30, &why), SourceStatus::kTimeout) << "no origin yet";
  // An hour ago: every frame of the 159 s scenario is due, so the next one comes at once (catch-up).
  std::ofstream(dir / "origin") << wire::RealtimeNowNs() - int64_t{3600} * 1'000'000'000 << "\n";
  ASSERT_EQ(source->Next(&frame, 30, &why), SourceStatus::kFrame) << why;
  EXPECT_TRUE(frame.features.has_value());

  config.time_origin_file = (dir / "bad").string();
  std::ofstream(dir / "bad") << "soon\n";
  source = sim::OpenSyntheticSource(config, &why);
  ASSERT_NE(source, nullptr) << why;
  ASSERT_TRUE(source->Start(&why)) << why;
  EXPECT_EQ(source->Next(&frame, 30, &why), SourceStatus::kError);
  EXPECT_NE(why.find((dir / "bad").string() + ": source.time_origin_file must hold one integer"), std::string::npos)
      << why;
}

// --- lightcap-edge processes ---

class SyntheticFeaturesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", 1);
    dir_ = lightcap::testing::ScratchDir();
    WriteKeypair(dir_, "host");
    WriteKeypair(dir_, "unit");
    DefaultScenario();  // simulate before the unit starts, so the two do not compete for the CPU
  }

  // Runs one unit (unit_id, source camera, mode, speed, origin) to its end against a receiver with `extra` args;
  // returns the unit's exit code and leaves the log in log_.
  int Run(const std::string& unit_id, const std::string& camera, const std::string& mode, double speed,
          int64_t origin_ns, const std::vector<std::string>& receiver_args) {
    std::string endpoint;
    ReceiverOptions options;
    options.extra = receiver_args;
    auto receiver = StartReceiver(dir_, options, &endpoint);
    EXPECT_FALSE(endpoint.empty()) << receiver->Output();
    const std::filesystem::path config = dir_ / "edge.yaml";
    std::ofstream(config) << "format: lightcap.edge/1\nunit_id: " << unit_id << "\nmode: " << mode
                          << "\nsource:\n  kind: synthetic\n  level: features\n  scenario: " << ScenarioFile().string()
                          << "\n  camera: " << camera << "\n  speed: " << speed << "\n  time_origin_ns: " << origin_ns
                          << "\nhost:\n  endpoint: " << endpoint << "\n  curve:\n"
                          << CurveYaml() << "heartbeat_period_s: 0.5\n";
    Process edge(EdgeBinary(), {"--config", config.string()}, dir_ / "edge.out");
    const std::optional<int> code = edge.Wait(kRunTimeout);
    edge_output_ = edge.Output();
    receiver->Signal(SIGTERM);
    EXPECT_TRUE(receiver->Wait(10s).has_value()) << "receiver did not stop";
    log_ = ReadLog(dir_ / "receiver.log");
    return code.value_or(-999);
  }

  const UnitRun& OnlyRun(const std::string& unit_id) {
    runs_ = SplitRuns(log_, unit_id);
    EXPECT_EQ(runs_.size(), 1u) << edge_output_;
    if (runs_.empty()) runs_.emplace_back();
    return runs_[0];
  }

  std::filesystem::path dir_;
  std::string edge_output_;
  std::vector<v1::Envelope> log_;
  std::vector<UnitRun> runs_;
};

// Time the unit needs from spawn to its hello: SimulateFeatures of the default studio (0.25 s here) plus start-up.
// The origin is placed this far ahead so that the first frames are not caught up; the test checks it was enough.
constexpr int64_t kStartMarginNs = 2'500'000'000;

TEST_F(SyntheticFeaturesTest, DeliversExactlyTheSimulatorsFramesInOrderOnTheScenarioClock) {
  const Simulated& sim = DefaultScenario();
  const std::vector<v1::Envelope>& expected = sim.features.at(sim.witness_unit);
  const double speed = 20.0;
  const int64_t origin_ns = wire::RealtimeNowNs() + kStartMarginNs;
  const std::filesystem::path arrivals = dir_ / "arrivals.txt";
  ASSERT_EQ(Run("w01", sim.witness, "calibration", speed, origin_ns, {"--arrivals", arrivals.string()}), 0)
      << edge_output_;
  const UnitRun& run = OnlyRun("w01");
  ASSERT_FALSE(run.hellos.empty());
  const double hello_after_origin_ms =
      static_cast<double>(run.hellos.front()->header().capture_timestamp_ns() - origin_ns) * 1e-6;
  EXPECT_EQ(run.hellos.front()->hello().source_kind(), "synthetic");
  ASSERT_EQ(run.features.size(), expected.size()) << edge_output_;
  for (size_t i = 0; i < expected.size(); ++i) {
    const v1::Envelope& got = *run.features[i];
    std::string diff;
    MessageDifferencer differencer;
    differencer.ReportDifferencesToString(&diff);
    EXPECT_TRUE(differencer.Compare(WithoutDetectTime(got.features()), expected[i].features()))
        << "frame " << i << " (index " << expected[i].features().frame_index() << "): " << diff;
    EXPECT_EQ(got.header().capture_timestamp_ns(), expected[i].header().capture_timestamp_ns()) << "frame " << i;
    if (i > 0) {
      EXPECT_LT(run.features[i - 1]->features().frame_index(), got.features().frame_index());
    }
    if (HasFailure()) break;  // one frame's report is enough
  }
  const v1::UnitStats& stats = run.heartbeats.back()->heartbeat().stats();
  EXPECT_EQ(stats.frames_captured(), expected.size());
  EXPECT_EQ(stats.frames_dropped(), 0u);
  EXPECT_EQ(stats.messages_dropped(), 0u);
  EXPECT_NE(edge_output_.find("source ended"), std::string::npos) << edge_output_;

  // Pacing: frame of scenario time t is due at origin + (t − start)/speed; lateness = arrival − due.
  std::map<uint64_t, int64_t> arrival_by_sequence;
  std::ifstream in(arrivals);
  std::string unit;
  uint64_t sequence = 0;
  int64_t arrival_ns = 0;
  while (in >> unit >> sequence >> arrival_ns) arrival_by_sequence[sequence] = arrival_ns;
  std::vector<double> lateness_ms;
  const int64_t offset_ns = sim.clock_offset_ns.at(sim.witness_unit);
  for (const v1::Envelope* e : run.features) {
    const auto it = arrival_by_sequence.find(e->header().sequence());
    ASSERT_NE(it, arrival_by_sequence.end()) << "no arrival time for sequence " << e->header().sequence();
    const int64_t true_ns = e->header().capture_timestamp_ns() - offset_ns;
    const int64_t due_ns = origin_ns + std::llround(static_cast<double>(true_ns - sim.timeline_start_ns) / speed);
    lateness_ms.push_back(static_cast<double>(it->second - due_ns) * 1e-6);
  }
  std::vector<double> sorted = lateness_ms;
  std::sort(sorted.begin(), sorted.end());
  const auto quantile = [&](double q) {
    return sorted[static_cast<size_t>(q * static_cast<double>(sorted.size() - 1))];
  };
  std::cout << "pacing over " << sorted.size() << " frames at speed " << speed << ": lateness min " << sorted.front()
            << " ms, p50 " << quantile(0.5) << " ms, p99 " << quantile(0.99) << " ms, max " << sorted.back() << " ms\n";
  RecordProperty("lateness_p99_ms", std::to_string(quantile(0.99)));
  // A frame is never early: the source sleeps until it is due on the same CLOCK_REALTIME the receiver reads.
  EXPECT_GE(sorted.front(), 0.0) << "a frame arrived before it was due";
  // Between due and arrival a frame crosses four threads (the source's wake-up, processing, the unit's network
  // thread, the receiver), each of which may wait up to one CFS scheduling period behind other runnable work on
  // this 2-core machine (sched_latency 6 ms·(1 + log2 2) = 12 ms): 4 × 12 ms ≈ 50 ms. Idle, it is ≈ 0.2 ms.
  EXPECT_LT(quantile(0.99), 50.0) << "p99 lateness (ms); the unit's hello came " << hello_after_origin_ms
                                  << " ms after the time origin (> 0: it started late, raise kStartMarginNs)";
}

TEST_F(SyntheticFeaturesTest, IdleModePublishesNoFeaturesButCountsEveryFrameCaptured) {
  const Simulated& sim = DefaultScenario();
  const size_t expected = sim.features.at(sim.witness_unit).size();
  ASSERT_EQ(Run("w01", sim.witness_unit, "idle", 400.0, 0, {}), 0) << edge_output_;
  const UnitRun& run = OnlyRun("w01");
  EXPECT_TRUE(run.features.empty()) << run.features.size() << " feature frames in idle mode";
  ASSERT_FALSE(run.heartbeats.empty());
  const v1::UnitStats& stats = run.heartbeats.back()->heartbeat().stats();
  EXPECT_EQ(stats.frames_captured(), expected) << "the camera's unit id selects it too";
  EXPECT_EQ(stats.frames_processed(), 0u);
}

TEST_F(SyntheticFeaturesTest, TrackingModeSendsMarkersAndThePatternOnlyOnEveryNthFrame) {
  const Simulated& sim = DefaultScenario();
  const std::vector<v1::Envelope>& expected = sim.features.at(sim.witness_unit);
  // The unit starts idle and the receiver's SetMode(tracking, every 5th) follows its hello: a frame made before
  // the command is not published at all, every later one under the tracking rule. The origin ahead of the start
  // normally puts the command before the first frame.
  const int64_t origin_ns = wire::RealtimeNowNs() + kStartMarginNs;
  ASSERT_EQ(Run("w01", sim.witness, "idle", 50.0, origin_ns, {"--set-mode", "tracking:5"}), 0) << edge_output_;
  const UnitRun& run = OnlyRun("w01");
  ASSERT_EQ(run.acks.size(), 1u);
  EXPECT_TRUE(run.acks[0]->ack().ok()) << run.acks[0]->ack().error();
  EXPECT_EQ(run.heartbeats.back()->heartbeat().stats().frames_captured(), expected.size());
  // The published frames are the simulator's last ones: all but those made while still idle.
  ASSERT_LE(run.features.size(), expected.size());
  ASSERT_GE(run.features.size(), expected.size() * 9 / 10) << "the SetMode came late: " << edge_output_;
  const size_t skipped = expected.size() - run.features.size();
  size_t kept = 0, dropped = 0;
  for (size_t i = skipped; i < expected.size(); ++i) {
    const v1::FeatureFrame& want = expected[i].features();
    const v1::FeatureFrame& got = run.features[i - skipped]->features();
    ASSERT_EQ(got.frame_index(), want.frame_index());
    const bool due = want.frame_index() % 5 == 0;
    ASSERT_EQ(got.has_pattern(), want.has_pattern() && due) << "frame index " << want.frame_index();
    if (want.has_pattern()) ++(due ? kept : dropped);
    if (got.has_pattern()) {
      EXPECT_TRUE(MessageDifferencer::Equals(got.pattern(), want.pattern()));
    }
    ASSERT_EQ(got.markers_size(), want.markers_size());
    for (int m = 0; m < want.markers_size(); ++m) {
      EXPECT_TRUE(MessageDifferencer::Equals(got.markers(m), want.markers(m))) << "frame " << want.frame_index();
    }
  }
  EXPECT_GT(kept, 0u);
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(run.heartbeats.back()->heartbeat().mode(), v1::MODE_TRACKING);
}

TEST_F(SyntheticFeaturesTest, ThePrincipalPseudoUnitStreamsThePrincipalCamerasViews) {
  const Simulated& sim = DefaultScenario();
  const std::string principal(session::kPrincipalPseudoUnitId);
  const std::vector<v1::Envelope>& expected = sim.features.at(principal);
  ASSERT_FALSE(expected.empty());
  ASSERT_EQ(Run(principal, principal, "calibration", 400.0, 0, {}), 0) << edge_output_;
  const UnitRun& run = OnlyRun(principal);
  ASSERT_EQ(run.features.size(), expected.size()) << edge_output_;
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_TRUE(MessageDifferencer::Equals(WithoutDetectTime(run.features[i]->features()), expected[i].features()))
        << "view " << i;
    EXPECT_EQ(run.features[i]->header().capture_timestamp_ns(), expected[i].header().capture_timestamp_ns());
  }
  EXPECT_EQ(run.hellos.front()->hello().nominal_fps(), 0.0) << "the principal's views come one per view, not at an fps";
}

}  // namespace
}  // namespace lightcap::edge::testing
