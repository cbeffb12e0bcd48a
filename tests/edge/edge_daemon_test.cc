// lightcap-edge against the test receiver: real processes, real ZeroMQ (CURVE) over tcp://127.0.0.1, real
// protobuf (issue 7 acceptance: streaming in order, loss only what the resend buffer cannot hold and exactly
// as reported, wrong keys refused, control channel, clean SIGTERM shutdown).
#include <signal.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <thread>

#include "edge/source/frame_source.h"
#ifdef LIGHTCAP_TEST_HAS_SIM
#include "common/studio/studio_yaml.h"
#include "sim/scenario.h"
#include "sim/studio_generator.h"
#endif
#include "tests/edge/edge_process.h"
#include "tests/testing/test_support.h"

namespace lightcap::edge::testing {
namespace {

using namespace std::chrono_literals;

// Generous: under qemu every process is emulated; the runs themselves take 1–4 s.
constexpr auto kRunTimeout = 60s;

std::string PatternSource(int frames, double fps) {
  return "  kind: pattern\n  width: 160\n  height: 120\n  fps: " + std::to_string(fps) +
         "\n  frame_limit: " + std::to_string(frames) + "\n";
}

// Kills the receiver (-9) once `after` records are in, restarts it on the same endpoint after `outage`.
void KillAndRestart(const std::filesystem::path& dir, std::unique_ptr<Process>* receiver, const std::string& endpoint,
                    size_t after, std::chrono::milliseconds outage) {
  ASSERT_TRUE(WaitForRecords(dir / "receiver.log", after, kRunTimeout));
  (*receiver)->Signal(SIGKILL);
  ASSERT_TRUE((*receiver)->Wait(5s).has_value());
  std::this_thread::sleep_for(outage);
  ReceiverOptions options;
  options.bind = endpoint;
  std::string again;
  *receiver = StartReceiver(dir, options, &again, 1);
  ASSERT_EQ(again, endpoint) << (*receiver)->Output();
}

class EdgeDaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", 1);
    dir_ = lightcap::testing::ScratchDir();
    WriteKeypair(dir_, "host");
    WriteKeypair(dir_, "unit");
  }
  std::filesystem::path log() const { return dir_ / "receiver.log"; }

  std::unique_ptr<Process> StartEdge(const std::filesystem::path& config) {
    return std::make_unique<Process>(EdgeBinary(), std::vector<std::string>{"--config", config.string()},
                                     dir_ / "edge.out");
  }

  // Runs an edge process to its end (the source's frame limit) and stops the receiver.
  int RunToEnd(const std::filesystem::path& config, Process* receiver) {
    auto edge = StartEdge(config);
    const std::optional<int> code = edge->Wait(kRunTimeout);
    edge_output_ = edge->Output();
    receiver->Signal(SIGTERM);
    EXPECT_TRUE(receiver->Wait(10s).has_value()) << "receiver did not stop";
    return code.value_or(-999);
  }

  // Streams `frames` pattern frames at 100 fps (edge.yaml gets `extra_yaml`), kills the receiver (-9) once 60
  // records are in and restarts it on the same endpoint after `outage`; the unit runs to its end and drains.
  // *run: the unit's one run in the receiver's log (pointing into log_records_).
  void RunThroughOutage(int frames, const std::string& extra_yaml, std::chrono::milliseconds outage, UnitRun* run) {
    std::string endpoint;
    auto receiver = StartReceiver(dir_, {}, &endpoint);
    ASSERT_FALSE(endpoint.empty());
    const auto config = WriteEdgeConfig(dir_, endpoint, PatternSource(frames, 100), CurveYaml(), extra_yaml);
    auto edge = StartEdge(config);
    KillAndRestart(dir_, &receiver, endpoint, 60, outage);
    ASSERT_EQ(edge->Wait(kRunTimeout).value_or(-999), 0) << edge->Output();
    edge_output_ = edge->Output();
    receiver->Signal(SIGTERM);
    ASSERT_TRUE(receiver->Wait(10s).has_value());
    log_records_ = ReadLog(log());
    const std::vector<UnitRun> runs = SplitRuns(log_records_, "w01");
    ASSERT_EQ(runs.size(), 1u);
    *run = runs[0];
  }

  std::filesystem::path dir_;
  std::string edge_output_;
  std::vector<v1::Envelope> log_records_;
};

const v1::UnitStats& LastStats(const UnitRun& run) { return run.heartbeats.back()->heartbeat().stats(); }

// Sequences 1..max of a run that are not in the log.
std::vector<uint64_t> MissingSequences(const UnitRun& run) {
  const std::set<uint64_t> seen(run.sequences.begin(), run.sequences.end());
  std::vector<uint64_t> missing;
  const uint64_t last = seen.empty() ? 0 : *seen.rbegin();
  for (uint64_t s = 1; s <= last; ++s) {
    if (seen.count(s) == 0) missing.push_back(s);
  }
  return missing;
}

TEST_F(EdgeDaemonTest, StreamsEveryFrameInOrderWithoutGaps) {
  std::string endpoint;
  auto receiver = StartReceiver(dir_, {}, &endpoint);
  ASSERT_FALSE(endpoint.empty()) << receiver->Output();
  const int frames = 120;
  const auto config =
      WriteEdgeConfig(dir_, endpoint, PatternSource(frames, 60), CurveYaml(), "heartbeat_period_s: 0.5\nframe_queue: 16\n");
  ASSERT_EQ(RunToEnd(config, receiver.get()), 0) << edge_output_;

  const std::vector<v1::Envelope> log = ReadLog(this->log());
  const std::vector<UnitRun> runs = SplitRuns(log, "w01");
  ASSERT_EQ(runs.size(), 1u);
  const UnitRun& run = runs[0];
  ASSERT_FALSE(log.empty());
  EXPECT_TRUE(log.front().has_hello()) << "the first message of a connection is the hello";
  ASSERT_EQ(run.features.size(), static_cast<size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    EXPECT_EQ(run.features[i]->features().frame_index(), static_cast<uint64_t>(i)) << "log position " << i;
    EXPECT_EQ(run.features[i]->features().image_size().width(), 160u);
    EXPECT_GT(run.features[i]->header().capture_timestamp_ns(), 0);
  }
  EXPECT_TRUE(MissingSequences(run).empty());
  EXPECT_EQ(std::set<uint64_t>(run.sequences.begin(), run.sequences.end()).size(), run.sequences.size())
      << "the receiver wrote a duplicate";
  ASSERT_FALSE(run.heartbeats.empty());
  const v1::UnitStats& stats = LastStats(run);
  EXPECT_EQ(stats.frames_captured(), static_cast<uint64_t>(frames));
  EXPECT_EQ(stats.frames_processed(), static_cast<uint64_t>(frames));
  EXPECT_EQ(stats.messages_dropped(), 0u);
  EXPECT_EQ(stats.handshake_failures(), 0u);
  EXPECT_EQ(run.hellos.front()->hello().source_kind(), "pattern");
  EXPECT_NE(edge_output_.find("source ended"), std::string::npos) << edge_output_;
}

TEST_F(EdgeDaemonTest, ReceiverKilledAndRestartedLosesNothingTheBufferHolds) {
  const int frames = 300;
  UnitRun run;
  ASSERT_NO_FATAL_FAILURE(RunThroughOutage(
      frames, "heartbeat_period_s: 0.25\nframe_queue: 16\ndelivery:\n  drain_timeout_s: 10\n", 600ms, &run));
  ASSERT_EQ(run.features.size(), static_cast<size_t>(frames)) << edge_output_;
  for (int i = 0; i < frames; ++i) EXPECT_EQ(run.features[i]->features().frame_index(), static_cast<uint64_t>(i));
  EXPECT_TRUE(MissingSequences(run).empty());
  EXPECT_GE(run.hellos.size(), 2u) << "a hello after the reconnect";
  const v1::UnitStats& stats = LastStats(run);
  EXPECT_GE(stats.reconnects(), 1u);
  EXPECT_EQ(stats.messages_dropped(), 0u);
  EXPECT_EQ(stats.messages_unconfirmed(), 0u);
}

TEST_F(EdgeDaemonTest, WithATooSmallBufferTheLossIsExactlyWhatTheUnitReports) {
  const int frames = 300;
  // ~60 bytes per feature message: the buffer holds ~25 of the ~100 frames made while the receiver is away.
  UnitRun run;
  ASSERT_NO_FATAL_FAILURE(RunThroughOutage(
      frames, "heartbeat_period_s: 0.25\ndelivery:\n  resend_buffer_bytes: 1500\n  drain_timeout_s: 10\n", 1000ms,
      &run));
  const v1::UnitStats& stats = LastStats(run);
  const uint64_t dropped = stats.messages_dropped();
  EXPECT_GT(dropped, 0u) << "the outage should overflow a 1500-byte buffer";
  EXPECT_EQ(stats.messages_unconfirmed(), 0u);
  EXPECT_EQ(MissingSequences(run).size(), dropped) << "the sequence gap equals the unit's count";
  // Every frame is a feature message that arrived, one the buffer dropped, or one the pipeline dropped before it
  // became a message (frames_dropped: possible when the emulated CPU is starved).
  EXPECT_EQ(run.features.size() + dropped + stats.frames_dropped(), static_cast<size_t>(frames));
  // The missing sequences are exactly the ranges the unit declared abandoned.
  std::set<uint64_t> abandoned;
  for (const auto* list : {&run.hellos, &run.heartbeats}) {
    for (const v1::Envelope* e : *list) {
      const auto& ranges = e->has_hello() ? e->hello().abandoned() : e->heartbeat().abandoned();
      for (const v1::SequenceRange& r : ranges) {
        for (uint64_t s = r.first(); s <= r.last(); ++s) abandoned.insert(s);
      }
    }
  }
  const std::vector<uint64_t> missing = MissingSequences(run);
  EXPECT_EQ(std::set<uint64_t>(missing.begin(), missing.end()), abandoned);
  // Frame indices still ascend: what the buffer held came first, then what was made after the reconnect.
  for (size_t i = 1; i < run.features.size(); ++i) {
    EXPECT_LT(run.features[i - 1]->features().frame_index(), run.features[i]->features().frame_index());
  }
}

TEST_F(EdgeDaemonTest, AUnitWithAKeyTheHostDoesNotAllowIsRefused) {
  WriteKeypair(dir_, "stranger");
  std::string endpoint;
  auto receiver = StartReceiver(dir_, {}, &endpoint);  // allows unit.pub only
  ASSERT_FALSE(endpoint.empty());
  const auto config = WriteEdgeConfig(dir_, endpoint, PatternSource(20, 20), CurveYaml("stranger"),
                                      "delivery:\n  drain_timeout_s: 0.5\n");
  EXPECT_EQ(RunToEnd(config, receiver.get()), 0) << edge_output_;
  EXPECT_EQ(CountRecords(log()), 0u) << "the receiver accepted a message from a refused unit";
  EXPECT_NE(edge_output_.find("refused this unit's key"), std::string::npos) << edge_output_;
  EXPECT_EQ(edge_output_.find("handshake failures 0"), std::string::npos) << edge_output_;
}

TEST_F(EdgeDaemonTest, AUnitWithTheWrongHostKeyIsRefused) {
  WriteKeypair(dir_, "impostor");
  std::string endpoint;
  auto receiver = StartReceiver(dir_, {}, &endpoint);
  ASSERT_FALSE(endpoint.empty());
  const auto config = WriteEdgeConfig(dir_, endpoint, PatternSource(20, 20), CurveYaml("unit", "impostor"),
                                      "delivery:\n  drain_timeout_s: 0.5\n");
  EXPECT_EQ(RunToEnd(config, receiver.get()), 0) << edge_output_;
  EXPECT_EQ(CountRecords(log()), 0u);
  EXPECT_NE(edge_output_.find("handshake with"), std::string::npos) << edge_output_;
  EXPECT_EQ(edge_output_.find("handshake failures 0"), std::string::npos) << edge_output_;
}

TEST_F(EdgeDaemonTest, CommandsAreAppliedAndAckedAndMalformedOnesRejected) {
  std::string endpoint;
  ReceiverOptions options;
  options.extra = {"--commands"};
  auto receiver = StartReceiver(dir_, options, &endpoint);
  ASSERT_FALSE(endpoint.empty());
  const auto config =
      WriteEdgeConfig(dir_, endpoint, PatternSource(100, 50), CurveYaml(), "heartbeat_period_s: 0.25\n");
  ASSERT_EQ(RunToEnd(config, receiver.get()), 0) << edge_output_;
  const std::vector<v1::Envelope> log_records = ReadLog(log());
  const std::vector<UnitRun> runs = SplitRuns(log_records, "w01");
  ASSERT_EQ(runs.size(), 1u);
  const UnitRun& run = runs[0];
  std::map<uint64_t, v1::CommandAck> acks;
  for (const v1::Envelope* e : run.acks) acks[e->ack().command_id()] = e->ack();
  ASSERT_EQ(acks.size(), 4u) << "acks for commands 1, 2, 4, 5; none for the unparseable 3";
  EXPECT_TRUE(acks[1].ok()) << acks[1].error();
  EXPECT_TRUE(acks[2].ok()) << acks[2].error();
  EXPECT_FALSE(acks[4].ok());
  EXPECT_NE(acks[4].error().find("set_thresholds"), std::string::npos) << acks[4].error();
  EXPECT_FALSE(acks[5].ok());
  EXPECT_NE(acks[5].error().find("some-other-unit"), std::string::npos) << acks[5].error();
  EXPECT_EQ(acks.count(3), 0u);
  const v1::Heartbeat& last = run.heartbeats.back()->heartbeat();
  EXPECT_EQ(last.stats().control_messages_rejected(), 2u) << "the garbage message and the invalid thresholds";
  EXPECT_EQ(last.mode(), v1::MODE_CALIBRATION);
  ASSERT_GT(run.features.size(), 20u);
  EXPECT_EQ(run.features.front()->features().exposure_us(), 10000.0) << "auto exposure before the command";
  const v1::FeatureFrame& late = run.features.back()->features();
  EXPECT_EQ(late.exposure_us(), 5000.0);
  EXPECT_EQ(late.analogue_gain(), 2.0);
}

TEST_F(EdgeDaemonTest, SigtermDrainsSendsALastHeartbeatAndExitsZero) {
  std::string endpoint;
  auto receiver = StartReceiver(dir_, {}, &endpoint);
  ASSERT_FALSE(endpoint.empty());
  const auto config = WriteEdgeConfig(dir_, endpoint, PatternSource(0, 50), CurveYaml(), "heartbeat_period_s: 5\n");
  auto edge = StartEdge(config);
  ASSERT_TRUE(WaitForRecords(log(), 20, kRunTimeout));
  edge->Signal(SIGTERM);
  const std::optional<int> code = edge->Wait(20s);
  ASSERT_TRUE(code.has_value()) << "lightcap-edge did not stop on SIGTERM";
  EXPECT_EQ(*code, 0) << edge->Output();
  EXPECT_NE(edge->Output().find("stopped by signal"), std::string::npos) << edge->Output();
  receiver->Signal(SIGTERM);
  ASSERT_TRUE(receiver->Wait(10s).has_value());
  const std::vector<v1::Envelope> log = ReadLog(this->log());
  ASSERT_FALSE(log.empty());
  ASSERT_TRUE(log.back().has_heartbeat()) << "the last message is the shutdown heartbeat";
  const UnitRun run = SplitRuns(log, "w01")[0];
  EXPECT_EQ(LastStats(run).frames_processed(), run.features.size());
  EXPECT_TRUE(MissingSequences(run).empty());
}

TEST_F(EdgeDaemonTest, ReplaysAnImageFolderInPlaintextDevelopmentMode) {
  const std::filesystem::path images = dir_ / "images";
  std::filesystem::create_directories(images);
  for (int i = 0; i < 5; ++i) {
    cv::Mat image(48, 64, CV_8UC3, cv::Scalar(10 * i, 100, 200));
    ASSERT_TRUE(cv::imwrite((images / ("frame_" + std::to_string(i) + ".png")).string(), image));
  }
  std::string endpoint;
  ReceiverOptions options;
  options.curve = false;
  auto receiver = StartReceiver(dir_, options, &endpoint);
  ASSERT_FALSE(endpoint.empty());
  const auto config = WriteEdgeConfig(dir_, endpoint, "  kind: files\n  path: " + images.string() + "\n", "none");
  ASSERT_EQ(RunToEnd(config, receiver.get()), 0) << edge_output_;
  const std::vector<v1::Envelope> log_records = ReadLog(log());
  const std::vector<UnitRun> runs = SplitRuns(log_records, "w01");
  ASSERT_EQ(runs.size(), 1u);
  ASSERT_EQ(runs[0].features.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(runs[0].features[i]->features().frame_index(), static_cast<uint64_t>(i));
    EXPECT_EQ(runs[0].features[i]->features().image_size().width(), 64u);
    EXPECT_EQ(runs[0].features[i]->features().image_size().height(), 48u);
  }
  EXPECT_EQ(runs[0].hellos.front()->hello().source_kind(), "files");
}

#ifndef LIGHTCAP_TEST_HAS_SIM
// An edge-only lightcap-edge (LIGHTCAP_BUILD_SIM=OFF: the aarch64 build, a unit) does not contain the simulator's
// synthetic source: an edge.yaml asking for it stops the unit with one line naming the field and the kinds it has.
TEST_F(EdgeDaemonTest, SyntheticSourceIsRefusedWithOneLineWithoutTheSimulator) {
  std::string endpoint;
  auto receiver = StartReceiver(dir_, {}, &endpoint);
  ASSERT_FALSE(endpoint.empty());
  const auto config = WriteEdgeConfig(dir_, endpoint, "  kind: synthetic\n  scenario: s.yaml\n  camera: w0\n",
                                      CurveYaml());
  EXPECT_EQ(RunToEnd(config, receiver.get()), 2) << edge_output_;
  EXPECT_NE(edge_output_.find(config.string() + ": source.kind: 'synthetic' is not in this build (this build has: "
                              "libcamera, v4l2, files, pattern)"),
            std::string::npos)
      << edge_output_;
}
#else
TEST_F(EdgeDaemonTest, SyntheticSourceStreamsRenderedFramesOfAScenarioCamera) {
  std::string endpoint;
  auto receiver = StartReceiver(dir_, {}, &endpoint);
  ASSERT_FALSE(endpoint.empty());
  const std::string scenario = (lightcap::testing::SourceDir() / "sim/scenarios/default.yaml").string();
  const auto config = WriteEdgeConfig(
      dir_, endpoint,
      "  kind: synthetic\n  scenario: " + scenario + "\n  camera: w0\n  frame_limit: 4\n  start_frame: 30\n",
      CurveYaml());
  ASSERT_EQ(RunToEnd(config, receiver.get()), 0) << edge_output_;
  const std::vector<v1::Envelope> log_records = ReadLog(log());
  const std::vector<UnitRun> runs = SplitRuns(log_records, "w01");
  ASSERT_EQ(runs.size(), 1u);
  ASSERT_EQ(runs[0].features.size(), 4u) << edge_output_;
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(runs[0].features[i]->features().frame_index(), static_cast<uint64_t>(30 + i));
    EXPECT_EQ(runs[0].features[i]->features().image_size().width(), 1920u);
  }
  EXPECT_EQ(runs[0].hellos.front()->hello().source_kind(), "synthetic");
}

// The daemon with the real detector (processor: detector) on rendered frames of the probing phase: the rig's
// markers arrive as MarkerDetections with the studio's colour class names.
TEST_F(EdgeDaemonTest, DetectorProcessorFindsTheRigMarkersInRenderedFrames) {
  const std::filesystem::path scenario_file = lightcap::testing::SourceDir() / "sim/scenarios/default.yaml";
  const sim::Scenario scenario = sim::LoadScenario(scenario_file);
  const sim::GeneratedStudio generated = sim::GenerateStudio(scenario);
  SaveStudio(sim::HostStudio(scenario, generated.truth), dir_ / "studio.yaml");
  const sim::Timeline& t = generated.timeline;
  const session::TruthProbe& probe = generated.truth.probes.at(0);
  const int64_t still_frame = (probe.window_begin_ns + probe.window_end_ns) / 2 - t.start_ns;
  const uint64_t start_frame = static_cast<uint64_t>(still_frame / t.frame_period_ns);
  ASSERT_FALSE(probe.rig_seen_by.empty());
  const std::string camera = probe.rig_seen_by.front();  // a witness that sees >= 3 markers of the still rig
  std::string endpoint;
  auto receiver = StartReceiver(dir_, {}, &endpoint);
  ASSERT_FALSE(endpoint.empty());
  const auto config =
      WriteEdgeConfig(dir_, endpoint,
                      "  kind: synthetic\n  scenario: " + scenario_file.string() + "\n  camera: " + camera +
                          "\n  frame_limit: 3\n  start_frame: " + std::to_string(start_frame) + "\n",
                      CurveYaml(), "processor: detector\ndetector:\n  studio: studio.yaml\n");
  ASSERT_EQ(RunToEnd(config, receiver.get()), 0) << edge_output_;
  const std::vector<v1::Envelope> log_records = ReadLog(log());
  const std::vector<UnitRun> runs = SplitRuns(log_records, "w01");
  ASSERT_EQ(runs.size(), 1u);
  ASSERT_EQ(runs[0].features.size(), 3u) << edge_output_;
  std::set<std::string> class_names;
  for (const MarkerColorClass& c : scenario.studio.rig->color_classes) class_names.insert(c.name);
  for (const v1::Envelope* e : runs[0].features) {
    EXPECT_GE(e->features().markers_size(), 3) << camera << " sees >= 3 markers of the still rig of probe 0";
    for (const v1::MarkerDetection& m : e->features().markers()) {
      EXPECT_EQ(class_names.count(m.color_class()), 1u) << m.color_class();
      EXPECT_GT(m.area_px(), 0.0);
    }
  }
}
#endif

}  // namespace
}  // namespace lightcap::edge::testing
