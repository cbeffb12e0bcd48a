// The synthetic source, level images: renders the frames one witness camera of a simulator scenario sees
// (lightcap::sim_edge_sources, registered into the edge as kind synthetic by sim/edge_sources/edge_sources.h;
// docs/edge.md "Frame sources").
//
// Frame n shows the scene at the scenario's true time FrameTime(start_frame + n): during the calibration phase
// the pattern of the latest view shown, during the probing phase the rig's markers at RigPoseAt, during the
// hand-eye phase both; background only between phases. frame_index is the scenario frame index, so tests tie a
// frame to the scenario's truth. Rendering takes tens of ms per 1080p frame: frames come at the configured fps
// (at most the scenario's) or as fast as the renderer allows, whichever is slower.
#include <opencv2/imgproc.hpp>

#include "common/base/error.h"
#include "common/wire/envelope.h"
#include "edge/source/frame_source.h"
#include "sim/edge_sources/edge_sources.h"
#include "sim/features.h"
#include "sim/render/pixel_ray_map.h"
#include "sim/render/srgb.h"
#include "sim/render/witness_renderer.h"
#include "sim/scenario.h"
#include "sim/studio_generator.h"

namespace lightcap::sim {
namespace {

using edge::BgrToFrame;
using edge::ExposureRequest;
using edge::Frame;
using edge::FrameSource;
using edge::PaceFrame;
using edge::SourceConfig;
using edge::SourceInfo;
using edge::SourceStatus;

// Linear RGB of a marker colour class: its rgb_linear, else the middle of its hue range at S 0.9, V 0.8.
Eigen::Vector3d ClassRgbLinear(const MarkerColorClass& c) {
  if (c.rgb_linear) return *c.rgb_linear;
  double span = c.hue_max_rad - c.hue_min_rad;
  if (span <= 0.0) span += 2.0 * std::numbers::pi;
  const double hue_deg = std::fmod(c.hue_min_rad + 0.5 * span, 2.0 * std::numbers::pi) * 180.0 / std::numbers::pi;
  cv::Mat hsv(1, 1, CV_32FC3, cv::Scalar(hue_deg, 0.9, 0.8)), rgb;
  cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
  const cv::Vec3f v = rgb.at<cv::Vec3f>(0, 0);
  return {sim::SrgbDecode(v[0]), sim::SrgbDecode(v[1]), sim::SrgbDecode(v[2])};
}

class SyntheticSource final : public FrameSource {
 public:
  SyntheticSource(const SourceConfig& config, sim::Scenario scenario, sim::GeneratedStudio generated,
                  const session::TruthCamera& camera)
      : config_(config), scenario_(std::move(scenario)), generated_(std::move(generated)), camera_(camera) {
    fps_ = config_.fps <= 0.0 ? scenario_.fps : std::min(config_.fps, scenario_.fps);
  }

  bool Start(std::string* why) override {
    try {
      ray_map_ = std::make_unique<sim::PixelRayMap>(sim::PixelRayMap::Build(camera_.intrinsics));
    } catch (const std::exception& e) {
      *why = std::string("synthetic source: camera '") + camera_.id + "': " + e.what();
      return false;
    }
    scene_.background.texture_seed = scenario_.seed ^ std::hash<std::string>{}(camera_.id);
    return true;
  }

  SourceStatus Next(Frame* frame, int timeout_ms, std::string* why) override {
    if (config_.frame_limit != 0 && delivered_ >= config_.frame_limit) return SourceStatus::kEnd;
    if (!PaceFrame(fps_, timeout_ms, &next_due_ns_)) return SourceStatus::kTimeout;
    const uint64_t n = config_.start_frame + delivered_;
    const sim::Timeline& t = generated_.timeline;
    const int64_t true_ns = t.FrameTime(static_cast<int64_t>(n));
    if (true_ns > t.end_ns) return SourceStatus::kEnd;
    SceneAt(true_ns);
    try {
      const cv::Mat bgr = sim::RenderWitnessFrame(*ray_map_, *camera_.T_world_cam, scene_,
                                                  scenario_.noise.sensor.witness, scenario_.seed * 1000003u + n);
      if (!BgrToFrame(bgr.data, bgr.cols, bgr.rows, bgr.step, config_.pixel_format, config_.yuv_matrix, frame, why)) {
        return SourceStatus::kError;
      }
    } catch (const std::exception& e) {
      *why = std::string("synthetic source: rendering frame ") + std::to_string(n) + " failed: " + e.what();
      return SourceStatus::kError;
    }
    const ExposureRequest exposure = CurrentExposure();
    frame->frame_index = n;
    frame->capture_timestamp_ns = wire::RealtimeNowNs();
    frame->exposure_us = exposure.auto_exposure ? 10000.0 : exposure.exposure_us;
    frame->analogue_gain = exposure.auto_exposure || exposure.analogue_gain == 0.0 ? 1.0 : exposure.analogue_gain;
    ++delivered_;
    return SourceStatus::kFrame;
  }

  void Stop() override {}

  SourceInfo info() const override {
    return {"synthetic", scenario_.file_name + " camera " + camera_.id, camera_.intrinsics.width,
            camera_.intrinsics.height, fps_};
  }

 private:
  void SceneAt(int64_t true_ns) {
    const sim::Timeline& t = generated_.timeline;
    const session::Truth& truth = generated_.truth;
    scene_.pattern.reset();
    scene_.markers.clear();
    if (true_ns >= t.calibration_begin_ns && true_ns <= t.calibration_end_ns) {
      const session::TruthView* shown = nullptr;
      for (const session::TruthView& view : truth.views) {
        if (view.timestamp_ns <= true_ns) shown = &view;
      }
      if (shown != nullptr) scene_.pattern = sim::PatternView{truth.pattern, shown->T_world_pattern};
    }
    const std::vector<session::TruthProbe>* stills = nullptr;
    if (scenario_.probing && true_ns >= t.probing_begin_ns && true_ns <= t.probing_end_ns) stills = &truth.probes;
    if (truth.hand_eye && true_ns >= t.hand_eye_begin_ns && true_ns <= t.hand_eye_end_ns) {
      stills = &truth.hand_eye->stations;
      scene_.pattern = sim::PatternView{truth.pattern, truth.hand_eye->T_world_pattern};
    }
    if (stills != nullptr && !stills->empty() && scenario_.studio.rig) {
      bool moving = false;
      const Rigid3d T_world_rig = sim::RigPoseAt(*stills, true_ns, &moving);
      for (const RigMarker& m : scenario_.studio.rig->markers) {
        const MarkerColorClass* c = scenario_.studio.rig->FindColorClass(m.color_class);
        scene_.markers.push_back({T_world_rig * m.position_rig_m, m.diameter_m,
                                  c != nullptr ? ClassRgbLinear(*c) : Eigen::Vector3d(0.5, 0.5, 0.5)});
      }
    }
  }

  SourceConfig config_;
  sim::Scenario scenario_;
  sim::GeneratedStudio generated_;
  session::TruthCamera camera_;
  std::unique_ptr<sim::PixelRayMap> ray_map_;
  sim::WitnessSceneView scene_;
  double fps_ = 0.0;
  uint64_t delivered_ = 0;
  int64_t next_due_ns_ = 0;
};

}  // namespace

std::unique_ptr<edge::FrameSource> MakeSyntheticImageSource(const edge::SourceConfig& config, std::string* why) {
  try {
    sim::Scenario scenario = sim::LoadScenario(config.scenario);
    sim::GeneratedStudio generated = sim::GenerateStudio(scenario);
    std::string known;
    for (const session::TruthCamera& c : generated.truth.cameras) {
      if (c.role != CameraRole::kWitness) continue;
      if (c.id == config.camera || c.unit_id == config.camera) {
        return std::make_unique<SyntheticSource>(config, std::move(scenario), std::move(generated), c);
      }
      known += (known.empty() ? "" : ", ") + c.id;
    }
    *why = "synthetic source: scenario " + config.scenario + " has no witness camera '" + config.camera +
           "' (witness cameras: " + known + ")";
  } catch (const InputError& e) {
    *why = std::string("synthetic source: ") + e.what();
  } catch (const std::exception& e) {
    *why = std::string("synthetic source: ") + config.scenario + ": " + e.what();
  }
  return nullptr;
}

}  // namespace lightcap::sim
