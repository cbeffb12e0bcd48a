// Shared by the simulator tests: a small scenario (fast at both levels), noise switches, error capture.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include "common/base/error.h"
#include "sim/scenario.h"
#include "sim/session_writer.h"
#include "tests/testing/test_support.h"

namespace lightcap::sim::testing {

// 3 small witness cameras, a principal, 7 views, 4 probes, 2 lamps; every σ as in the default scenario.
inline const char* kSmallScenario = R"(format: lightcap.scenario/1
name: small
seed: 5
fps: 10
studio:
  format: lightcap.studio/1
  cameras:
    - id: film
      role: principal
      intrinsics: {model: pinhole_brown_conrady, image_width: 640, image_height: 360, params: [600, 600, 319.5, 179.5, -0.05, 0.01, 0, 0, 0]}
    - id: probe
      role: probe
      intrinsics: {model: kannala_brandt, image_width: 600, image_height: 400, params: [116, 116, 299.5, 199.5, 0.02, -0.004, 0.0005, -0.00005]}
  pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.1, circle_diameter_m: 0.07}
  rig:
    color_classes:
      - {name: red, hue_deg: [340, 20], rgb_linear: [0.8, 0.03, 0.02]}
      - {name: blue, hue_deg: [200, 250]}
    markers:
      - {id: r0, color_class: red, position_rig_m: [0.25, 0, 0], diameter_m: 0.06}
      - {id: b0, color_class: blue, position_rig_m: [0, 0.25, 0.05], diameter_m: 0.06}
      - {id: r1, color_class: red, position_rig_m: [-0.25, 0, 0.1], diameter_m: 0.06}
      - {id: b1, color_class: blue, position_rig_m: [0, -0.25, 0.15], diameter_m: 0.06}
    T_rig_cam: {rotation_wxyz: [1, 0, 0, 0], translation_m: [0, 0, 0.15]}
  radiometric_alpha: -0.05
witness_ring:
  count: 3
  set_size_m: [3, 3]
  height_m: 2.2
  look_at_m: [0, 0, 0.6]
  start_azimuth_deg: 20
  intrinsics: {model: pinhole_brown_conrady, image_width: 400, image_height: 300, params: [260, 260, 199.5, 149.5, -0.1, 0.02, 0, 0, 0]}
placements:
  - {camera: film, position_m: [0.35, -3.0, 1.6], look_at_m: [0.35, 0, 0.7]}
calibration:
  generate: {count: 6, centre_min_m: [-0.6, -0.6, 0.9], centre_max_m: [0.6, 0.6, 1.5]}
probing:
  window_s: 0.5
  transit_s: 0.5
  path: {count: 4, area_min_m: [-0.8, -0.8], area_max_m: [0.8, 0.8], height_m: [1.0, 1.4]}
lamps:
  - {id: key, position_m: [1.8, -1.5, 3.0], aim_at_m: [0, 0, 1.0], peak_intensity: 2000, beam_angle_deg: 60, radius_m: 0.1}
  - {id: fill, position_m: [-1.8, -1.0, 2.4], aim_at_m: [0, 0, 1.0], k1: -3000, k2: 800}
noise: {clock_offset_ns: 20000}
)";

inline Scenario SmallScenario() { return ParseScenario(kSmallScenario, "small.yaml"); }

inline std::filesystem::path DefaultScenarioPath() {
  return lightcap::testing::SourceDir() / "sim" / "scenarios" / "default.yaml";
}

// Every measurement σ, dropout and clock offset 0 (sensor noise of the images level too).
inline void SwitchOffNoise(Scenario* s) { s->noise = NoiseSpec{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, {}}; }

// The default scenario with every noise off, written to <temp>/<prefix><pid> (one folder per process: ctest runs
// every test of a suite as its own process, in parallel). The caller removes it.
inline std::filesystem::path WriteNoiseFreeDefaultSession(const std::string& prefix) {
  Scenario s = LoadScenario(DefaultScenarioPath());
  SwitchOffNoise(&s);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
  SimulationOptions options;
  options.replace_existing = true;
  WriteSession(s, options, dir);
  return dir;
}

using lightcap::testing::ErrorOf;

}  // namespace lightcap::sim::testing
