// Images level: renders calibration views, witness capture frames and HDR probes with sim/render/ and writes them.
#include "sim/image_output.h"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <numbers>

#include "common/base/error.h"
#include "sim/observation.h"
#include "sim/render/bracket.h"
#include "sim/render/hdr_io.h"
#include "sim/render/pixel_ray_map.h"
#include "sim/render/probe_renderer.h"
#include "sim/render/srgb.h"
#include "sim/render/witness_renderer.h"
#include "sim/streams.h"

namespace lightcap::sim {
namespace {

// A colour class without rgb_linear is drawn in the middle of its hue range, saturation 0.9, value 0.8
// (encoded), converted to linear: well inside the class's HSV box for the usual minimums (0.5, 0.25).
Eigen::Vector3d MarkerRgbLinear(const MarkerColorClass& c) {
  if (c.rgb_linear) return *c.rgb_linear;
  double span = c.hue_max_rad - c.hue_min_rad;
  if (span <= 0.0) span += 2.0 * std::numbers::pi;
  const double hue_deg = std::fmod(c.hue_min_rad + 0.5 * span, 2.0 * std::numbers::pi) * 180.0 / std::numbers::pi;
  const double s = 0.9, v = 0.8;
  const double chroma = v * s;
  const double h = hue_deg / 60.0;
  const double x = chroma * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0));
  Eigen::Vector3d rgb;
  if (h < 1)
    rgb = {chroma, x, 0};
  else if (h < 2)
    rgb = {x, chroma, 0};
  else if (h < 3)
    rgb = {0, chroma, x};
  else if (h < 4)
    rgb = {0, x, chroma};
  else if (h < 5)
    rgb = {x, 0, chroma};
  else
    rgb = {chroma, 0, x};
  rgb += Eigen::Vector3d::Constant(v - chroma);
  return Eigen::Vector3d(SrgbDecode(rgb.x()), SrgbDecode(rgb.y()), SrgbDecode(rgb.z()));
}

std::vector<MarkerView> RigMarkers(const Rig& rig, const Rigid3d& T_world_rig) {
  std::vector<MarkerView> out;
  for (const RigMarker& m : rig.markers) {
    const MarkerColorClass* c = rig.FindColorClass(m.color_class);
    out.push_back({T_world_rig * m.position_rig_m, m.diameter_m,
                   c != nullptr ? MarkerRgbLinear(*c) : Eigen::Vector3d(0.5, 0.5, 0.5)});
  }
  return out;
}

uint64_t ImageSeed(uint64_t seed, const std::string& name) { return StreamRng(seed, "render/" + name).NextU64(); }

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (ec || !cv::imwrite(path.string(), image)) throw InputError(path.string() + ": cannot write the image");
}

std::string ProbeExtension(const Scenario& s) {
  return s.probe_exposure.hdr_format == HdrFormat::kOpenExr ? ".exr" : ".hdr";
}

}  // namespace

std::vector<ProbeCaptureFiles> PlannedProbeFiles(const Scenario& s, const GeneratedStudio& g) {
  std::vector<ProbeCaptureFiles> out;
  for (const session::TruthProbe& p : g.truth.probes) {
    ProbeCaptureFiles files;
    if (s.probe_exposure.exposure_times_s.empty()) {
      files.image_files.push_back(session::SessionPaths::RelativeProbeHdr(p.index, ProbeExtension(s)));
    } else {
      for (std::size_t k = 0; k < s.probe_exposure.exposure_times_s.size(); ++k) {
        files.image_files.push_back(session::SessionPaths::RelativeProbeBracket(p.index, static_cast<int>(k)));
        files.exposure_times_s.push_back(s.probe_exposure.exposure_times_s[k]);
      }
    }
    out.push_back(std::move(files));
  }
  return out;
}

void WriteImages(const Scenario& s, const GeneratedStudio& g, const session::SessionPaths& paths,
                 const std::vector<ProbeCaptureFiles>& probe_files, const ImageProgress& progress,
                 std::vector<std::string>* files) {
  const session::Truth& truth = g.truth;
  std::vector<const session::TruthCamera*> pattern_cameras, witnesses;
  const session::TruthCamera* probe_camera = nullptr;
  for (const session::TruthCamera& c : truth.cameras) {
    if (c.role != CameraRole::kProbe) pattern_cameras.push_back(&c);
    if (c.role == CameraRole::kWitness) witnesses.push_back(&c);
    if (c.role == CameraRole::kProbe) probe_camera = &c;
  }
  const int total =
      static_cast<int>(pattern_cameras.size() * truth.views.size() + witnesses.size() * truth.probes.size() +
                       truth.probes.size() + (truth.hand_eye ? truth.hand_eye->stations.size() : 0));
  int done = 0;
  const auto step = [&](const char* stage) {
    ++done;
    if (progress) progress(stage, done, total);
  };
  const auto relative = [&](const std::filesystem::path& p) {
    return std::filesystem::relative(p, paths.root()).generic_string();
  };

  for (const session::TruthCamera* cam : pattern_cameras) {
    const PixelRayMap ray_map = PixelRayMap::Build(cam->intrinsics);
    WitnessSceneView scene;
    scene.background.texture_seed = ImageSeed(s.seed, "background/" + cam->id);
    for (const session::TruthView& view : truth.views) {
      scene.pattern = PatternView{truth.pattern, view.T_world_pattern};
      const cv::Mat frame = RenderWitnessFrame(ray_map, *cam->T_world_cam, scene, s.noise.sensor.witness,
                                               ImageSeed(s.seed, "view/" + cam->id + "/" + std::to_string(view.index)));
      const std::filesystem::path path = paths.CalibImage(cam->id, view.index);
      WritePng(path, frame);
      files->push_back(relative(path));
      step("calibration images");
    }
    if (cam->role != CameraRole::kWitness) continue;
    scene.pattern.reset();
    for (const session::TruthProbe& probe : truth.probes) {
      scene.markers = RigMarkers(*s.studio.rig, probe.T_world_rig);
      const cv::Mat frame =
          RenderWitnessFrame(ray_map, *cam->T_world_cam, scene, s.noise.sensor.witness,
                             ImageSeed(s.seed, "capture/" + cam->id + "/" + std::to_string(probe.index)));
      const std::string rel = session::SessionPaths::RelativeWitnessCapture(cam->id, probe.index);
      WritePng(paths.Resolve(rel), frame);
      files->push_back(rel);
      step("witness capture frames");
    }
  }

  ProbeRenderOptions options;
  options.max_field_angle_rad = s.probe_max_field_angle_rad;
  for (const session::TruthProbe& probe : truth.probes) {
    std::vector<LampEmitter> emitters;
    for (const session::TruthLamp& lamp : truth.lamps) {
      const double brightness = LampBrightness(probe.T_world_probe, lamp, truth.radiometric_alpha);
      if (brightness > 0.0) emitters.push_back({lamp.position_m, lamp.radius_m, brightness, {1.0, 1.0, 1.0}});
    }
    const cv::Mat hdr =
        RenderProbeHdr(probe_camera->intrinsics, probe.T_world_probe, emitters, s.probe_environment,
                       s.noise.sensor.probe, ImageSeed(s.seed, "probe/" + std::to_string(probe.index)), options);
    const std::string hdr_rel = session::SessionPaths::RelativeProbeHdr(probe.index, ProbeExtension(s));
    std::string why;
    if (!WriteRadianceHdr(paths.Resolve(hdr_rel), hdr, &why))
      throw InputError(paths.Resolve(hdr_rel).string() + ": " + why);
    files->push_back(hdr_rel);
    const ProbeCaptureFiles& planned = probe_files[static_cast<std::size_t>(probe.index)];
    for (std::size_t k = 0; k < planned.exposure_times_s.size(); ++k) {
      const cv::Mat ldr =
          ExposeBracket(hdr, planned.exposure_times_s[k], s.probe_exposure.response, s.noise.sensor.bracket,
                        ImageSeed(s.seed, "bracket/" + std::to_string(probe.index) + "/" + std::to_string(k)));
      WritePng(paths.Resolve(planned.image_files[k]), ldr);
      files->push_back(planned.image_files[k]);
    }
    step("probe images");
  }

  if (truth.hand_eye && probe_camera != nullptr) {
    // The probe's 8-bit view of the standing pattern at every station: the witness renderer through the fisheye's
    // inverse model. The ray map at a 2 px step keeps memory at 12 bytes per 4 pixels; its bilinear error on this
    // lens stays far below the detector's centroid noise (pixel_ray_map.h). Pixels past the image circle show the
    // background (the renderer knows no field-of-view limit).
    const PixelRayMap ray_map = PixelRayMap::Build(probe_camera->intrinsics, /*step_px=*/2);
    WitnessSceneView scene;
    scene.background.texture_seed = ImageSeed(s.seed, "background/handeye");
    scene.pattern = PatternView{truth.pattern, truth.hand_eye->T_world_pattern};
    for (const session::TruthProbe& station : truth.hand_eye->stations) {
      const cv::Mat frame = RenderWitnessFrame(ray_map, station.T_world_probe, scene, s.noise.sensor.witness,
                                               ImageSeed(s.seed, "handeye/" + std::to_string(station.index)));
      const std::string rel = session::SessionPaths::RelativeHandEyeImage(station.index);
      WritePng(paths.Resolve(rel), frame);
      files->push_back(rel);
      step("hand-eye images");
    }
  }
}

}  // namespace lightcap::sim
