// The probe scene the HDR tests share: two lamps of known pixel radiance (40 and 2) seen by the default probe lens
// (downscaled) looking straight up, over a studio environment the test chooses (the dynamic range under test).
#pragma once

#include <opencv2/core.hpp>

#include <cmath>
#include <numbers>
#include <vector>

#include "common/camera/camera_model.h"
#include "host/lights/synthetic_lights.h"
#include "sim/render/probe_renderer.h"

namespace lightcap::probe::test_scene {

inline constexpr double kDeg = std::numbers::pi / 180.0;
inline constexpr double kLampPixelRadiance[2] = {40.0, 2.0};

// The default probe lens at 1/factor of its resolution.
inline CameraIntrinsics Probe(int factor) { return DownscaledIntrinsics(lights::SyntheticProbeCamera(), factor); }

// A point `d` metres from the probe at azimuth/elevation (rad) in the probe's frame (z up).
inline Eigen::Vector3d At(double azimuth, double elevation, double d) {
  return d * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                             std::sin(elevation));
}

// Renders the two lamps (10 cm discs at 3 m / 3.5 m) so that their mean pixel radiance is kLampPixelRadiance;
// *stats gets each lamp's footprint (coverage_px) and sums.
inline cv::Mat TwoLampRadiance(const CameraIntrinsics& probe, const sim::ProbeEnvironment& env,
                               std::vector<sim::ProbeLampStats>* stats) {
  std::vector<sim::LampEmitter> lamps(2);
  lamps[0].center_world = At(20 * kDeg, 55 * kDeg, 3.0);
  lamps[1].center_world = At(230 * kDeg, 40 * kDeg, 3.5);
  for (sim::LampEmitter& l : lamps) {
    l.radius_m = 0.1;
    l.brightness = 1.0;
  }
  sim::ProbeRenderOptions o;
  o.max_field_angle_rad = 95 * kDeg;
  sim::RenderProbeHdr(probe, Rigid3d(), lamps, env, {}, 1, o, stats);  // the footprints' areas
  for (std::size_t k = 0; k < lamps.size(); ++k) lamps[k].brightness = kLampPixelRadiance[k] * (*stats)[k].coverage_px;
  return sim::RenderProbeHdr(probe, Rigid3d(), lamps, env, {}, 1, o, stats);
}

}  // namespace lightcap::probe::test_scene
