// The features-level synthetic source: the FeatureFrames the simulator makes for one unit of a scenario, handed
// out on the scenario's timeline, `speed` times faster than the wall clock (lightcap::sim_edge_sources,
// sim/edge_sources/edge_sources.h; docs/edge.md "Frame sources").
//
// Start() runs sim::SimulateFeatures(scenario, GenerateStudio(scenario), kFeatures) once (a second or two for the
// default studio) and keeps this unit's FeatureFrames only. The frame of scenario time t (the true capture time)
// is due at wall time origin + (t − Timeline::start_ns)/speed, origin = source.time_origin_ns (CLOCK_REALTIME), or
// the integer in source.time_origin_file once that file exists (Next() looks every 20 ms and hands out nothing
// before: the start handshake of lightcap demo, which writes it once every unit is connected to serve), or the end
// of Start(); frames already due come at once (catch-up). Each Frame carries no pixels, only the
// simulator's FeatureFrame unchanged in Frame::features, and capture_timestamp_ns = the simulator's value: this
// source's sensor clock is the scenario's clock (true time + the unit's simulated clock offset), not the wall
// clock. The simulator's hellos and heartbeats are skipped (the unit makes its own), and its message_loss is set to
// 0: every frame is handed out, losses are the real network's. After the last frame the source ends (kEnd).
//
// Test hook: LIGHTCAP_SIM_SLOW_START=CAMERA:SECONDS (camera id or unit id) makes that camera's Start() take SECONDS
// longer, a unit that comes up late (tests/e2e/demo_test.cc).
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "common/base/error.h"
#include "common/session/session_folder.h"
#include "common/wire/envelope.h"
#include "edge/source/frame_source.h"
#include "sim/edge_sources/edge_sources.h"
#include "sim/features.h"
#include "sim/scenario.h"
#include "sim/studio_generator.h"

namespace lightcap::sim {
namespace {

using edge::Frame;
using edge::FrameSource;
using edge::SourceConfig;
using edge::SourceInfo;
using edge::SourceStatus;

class SyntheticFeaturesSource final : public FrameSource {
 public:
  SyntheticFeaturesSource(const SourceConfig& config, sim::Scenario scenario, sim::GeneratedStudio generated,
                          session::TruthCamera camera, std::string stream_unit_id)
      : config_(config),
        scenario_(std::move(scenario)),
        generated_(std::move(generated)),
        camera_(std::move(camera)),
        stream_unit_id_(std::move(stream_unit_id)) {}

  bool Start(std::string* why) override {
    if (!SlowStart(why)) return false;
    try {
      // GenerateStudio does not read message_loss: generated_ is that of this scenario too.
      sim::Scenario scenario = scenario_;
      scenario.noise.message_loss = 0.0;  // the unit's publisher and the real network decide what is lost
      timeline_start_ns_ = generated_.timeline.start_ns;
      sim::SimulatedFeatures simulated =
          sim::SimulateFeatures(scenario, generated_, session::SimulationLevel::kFeatures);
      for (v1::SessionRecord& record : simulated.records) {
        if (!record.has_envelope() || !record.envelope().has_features()) continue;
        if (record.envelope().header().unit_id() != stream_unit_id_) continue;
        const int64_t capture_ns = record.envelope().header().capture_timestamp_ns();
        frames_.push_back({capture_ns - camera_.clock_offset_ns, capture_ns,
                           std::move(*record.mutable_envelope()->mutable_features())});
      }
    } catch (const std::exception& e) {
      *why = "synthetic source: " + scenario_.file_name + ": simulating the features failed: " + e.what();
      return false;
    }
    generated_ = {};  // only the frames are needed from here on
    // The log is in host-time order, which is each unit's capture order; kept stable for equal times.
    std::stable_sort(frames_.begin(), frames_.end(),
                     [](const Pending& a, const Pending& b) { return a.true_ns < b.true_ns; });
    if (frames_.empty()) {
      *why = "synthetic source: scenario " + scenario_.file_name + " has no feature frames for camera '" + camera_.id +
             "'";
      return false;
    }
    origin_ns_ = config_.time_origin_ns != 0         ? config_.time_origin_ns
                 : !config_.time_origin_file.empty() ? 0  // read in Next() once the file exists
                                                     : wire::RealtimeNowNs();
    return true;
  }

  SourceStatus Next(Frame* frame, int timeout_ms, std::string* why) override {
    if (next_ >= frames_.size() || (config_.frame_limit != 0 && next_ >= config_.frame_limit)) {
      return SourceStatus::kEnd;
    }
    if (origin_ns_ == 0) {
      if (!ReadOriginFile(why)) return SourceStatus::kError;
      if (origin_ns_ == 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(std::clamp(timeout_ms, 0, 20)));
        return SourceStatus::kTimeout;
      }
    }
    Pending& pending = frames_[next_];
    const int64_t due_ns = DueNs(pending.true_ns);
    const int64_t now_ns = wire::RealtimeNowNs();
    if (due_ns > now_ns) {
      // Sleep on CLOCK_REALTIME itself, so a step of the wall clock moves the schedule with it.
      const int64_t wake_ns = std::min(due_ns, now_ns + int64_t{timeout_ms} * 1000000);
      const timespec wake{static_cast<time_t>(wake_ns / 1000000000), static_cast<long>(wake_ns % 1000000000)};
      while (clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
      }
      if (wire::RealtimeNowNs() < due_ns) return SourceStatus::kTimeout;
    }
    v1::FeatureFrame& features = pending.features;
    frame->storage.clear();
    frame->width = static_cast<int>(features.image_size().width());
    frame->height = static_cast<int>(features.image_size().height());
    frame->frame_index = features.frame_index();
    frame->capture_timestamp_ns = pending.capture_ns;
    frame->exposure_us = features.exposure_us();
    frame->analogue_gain = features.analogue_gain();
    frame->features = std::move(features);  // handed out once; the slot is not read again
    ++next_;
    return SourceStatus::kFrame;
  }

  void Stop() override {}

  SourceInfo info() const override {
    const int width = camera_.intrinsics.width, height = camera_.intrinsics.height;
    const bool principal = stream_unit_id_ == session::kPrincipalPseudoUnitId;
    char speed[32];
    std::snprintf(speed, sizeof speed, "%g", config_.speed);
    return {"synthetic",
            scenario_.file_name + " camera " + camera_.id + " (features of unit " + stream_unit_id_ + ", speed " +
                speed + ")",
            width, height, principal ? 0.0 : scenario_.fps * config_.speed};
  }

  // Not live: the pipeline waits for the processor rather than dropping a frame, so every simulated frame is
  // published; a frame the processor is late for goes out late, never lost.
  bool live() const override { return false; }

 private:
  struct Pending {
    int64_t true_ns = 0;     // scenario (true) capture time
    int64_t capture_ns = 0;  // the simulator's capture_timestamp_ns: true time + the unit's clock offset
    v1::FeatureFrame features;
  };

  // source.time_origin_file: absent → origin_ns_ stays 0 (not yet); present → its integer (CLOCK_REALTIME ns > 0).
  // The writer renames it into place (WriteTextFileAtomically), so a file that exists is whole.
  bool ReadOriginFile(std::string* why) {
    std::ifstream in(config_.time_origin_file);
    if (!in) return true;
    long long origin = 0;
    std::string rest;
    if (!(in >> origin) || origin <= 0 || (in >> rest)) {
      *why = "synthetic source: " + config_.time_origin_file +
             ": source.time_origin_file must hold one integer, the CLOCK_REALTIME ns of the timeline's start (> 0)";
      return false;
    }
    origin_ns_ = origin;
    return true;
  }

  // LIGHTCAP_SIM_SLOW_START=CAMERA:SECONDS: this camera's unit comes up SECONDS late (a test hook).
  bool SlowStart(std::string* why) const {
    const char* env = std::getenv("LIGHTCAP_SIM_SLOW_START");
    if (env == nullptr || *env == '\0') return true;
    const std::string value = env;
    const size_t colon = value.rfind(':');
    char* end = nullptr;
    const double seconds = colon == std::string::npos ? -1.0 : std::strtod(value.c_str() + colon + 1, &end);
    if (colon == std::string::npos || end == value.c_str() + colon + 1 || *end != '\0' || !(seconds >= 0.0) ||
        seconds > 600.0) {
      *why = "synthetic source: LIGHTCAP_SIM_SLOW_START='" + value + "': expected CAMERA:SECONDS (0-600)";
      return false;
    }
    const std::string who = value.substr(0, colon);
    if (who == camera_.id || who == stream_unit_id_ || who == config_.camera)
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    return true;
  }

  int64_t DueNs(int64_t true_ns) const {
    return origin_ns_ + std::llround(static_cast<double>(true_ns - timeline_start_ns_) / config_.speed);
  }

  SourceConfig config_;
  sim::Scenario scenario_;
  sim::GeneratedStudio generated_;
  session::TruthCamera camera_;
  std::string stream_unit_id_;  // header.unit_id of this camera's records in the simulated log
  std::vector<Pending> frames_;
  size_t next_ = 0;
  int64_t timeline_start_ns_ = 0;
  int64_t origin_ns_ = 0;
};

}  // namespace

std::unique_ptr<edge::FrameSource> MakeSyntheticFeaturesSource(const edge::SourceConfig& config, std::string* why) {
  if (!(config.speed > 0.0) || !std::isfinite(config.speed)) {
    *why = "synthetic source: speed must be > 0";
    return nullptr;
  }
  try {
    sim::Scenario scenario = sim::LoadScenario(config.scenario);
    sim::GeneratedStudio generated = sim::GenerateStudio(scenario);
    std::string known;
    for (const session::TruthCamera& c : generated.truth.cameras) {
      session::TruthCamera camera = c;  // a copy: `generated` moves into the source below
      if (c.role == CameraRole::kWitness) {
        if (c.id == config.camera || c.unit_id == config.camera) {
          std::string unit_id = c.unit_id;
          return std::make_unique<SyntheticFeaturesSource>(config, std::move(scenario), std::move(generated),
                                                           std::move(camera), std::move(unit_id));
        }
        known += (known.empty() ? "" : ", ") + c.id;
      } else if (c.role == CameraRole::kPrincipal) {
        if (c.id == config.camera || config.camera == session::kPrincipalPseudoUnitId) {
          return std::make_unique<SyntheticFeaturesSource>(config, std::move(scenario), std::move(generated),
                                                           std::move(camera),
                                                           std::string(session::kPrincipalPseudoUnitId));
        }
        known += (known.empty() ? "" : ", ") + c.id + " (principal)";
      }
    }
    *why = "synthetic source: scenario " + config.scenario + " has no witness or principal camera '" + config.camera +
           "' (cameras: " + known + ")";
  } catch (const InputError& e) {
    *why = std::string("synthetic source: ") + e.what();
  } catch (const std::exception& e) {
    *why = std::string("synthetic source: ") + config.scenario + ": " + e.what();
  }
  return nullptr;
}

}  // namespace lightcap::sim
