// A simulated studio (scenario file, format lightcap.scenario/1, docs/formats.md "Scenario file").
//
//   Scenario s = LoadScenario("sim/scenarios/default.yaml");   // strict: InputError "file:line: field: ..."
//   GeneratedStudio g = GenerateStudio(s);                      // sim/studio_generator.h
//
// The Scenario mirrors the file: generators are described, not yet run (GenerateStudio runs them). SI units
// (metres, radians, seconds) inside; degrees only in the file. Poses T_a_b map frame b to frame a (Rigid3d).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/studio/studio.h"
#include "sim/render/bracket.h"
#include "sim/render/probe_renderer.h"
#include "sim/render/sensor_noise.h"

namespace lightcap::sim {

inline constexpr std::string_view kScenarioFormat = "lightcap.scenario/1";
inline constexpr int64_t kDefaultStartTimeNs = 1700000000000000000;

// Witness cameras on an ellipse around the set, all looking at one point (docs/formats.md "Witness ring").
struct WitnessRing {
  int count = 0;
  Eigen::Vector2d set_size_m = Eigen::Vector2d::Zero();  // x, y extent of the set
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  double margin_m = 0.5;  // ellipse semi-axes = set_size/2 + margin
  double height_m = 0.0;
  Eigen::Vector3d look_at_m = Eigen::Vector3d(0, 0, 1);
  double start_azimuth_rad = 0.0;
  CameraIntrinsics intrinsics;  // complete
  std::string id_prefix = "w";
  std::string unit_id_prefix = "edge-";

  std::string CameraId(int i) const { return id_prefix + std::to_string(i); }
};

// A camera pose from a centre and a look-at point (docs/formats.md "Placement").
struct CameraPlacement {
  std::string camera_id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d look_at_m = Eigen::Vector3d::Zero();
  double roll_rad = 0.0;
};

// Random calibration views (docs/formats.md "Calibration", generate).
struct ViewGenerator {
  int count = 0;
  Eigen::Vector3d centre_min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_max_m = Eigen::Vector3d::Zero();
  double max_tilt_rad = 20.0 * std::numbers::pi / 180.0;
  int min_cameras = 2;
  uint64_t seed = 1;  // the layout's own seed: Scenario::seed (--seed) changes the noise, not the views
};

struct CalibrationPlan {
  double view_interval_s = 0.5;
  int floor_view_index = 0;
  std::vector<Rigid3d> views;  // explicit T_world_pattern
  std::optional<ViewGenerator> generate;
  double max_view_angle_rad = 75.0 * std::numbers::pi / 180.0;
  int min_views_per_camera = 3;
};

enum class ProbeLayout { kGrid, kRandom };

// Random probe poses (docs/formats.md "Probing", path).
struct ProbePathGenerator {
  int count = 0;
  ProbeLayout layout = ProbeLayout::kGrid;
  Eigen::Vector2d area_min_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d area_max_m = Eigen::Vector2d::Zero();
  double height_min_m = 0.0;
  double height_max_m = 0.0;
  double max_tilt_rad = 10.0 * std::numbers::pi / 180.0;
  uint64_t seed = 1;  // the layout's own seed: Scenario::seed (--seed) changes the noise, not the path
};

struct ProbingPlan {
  double window_s = 1.0;
  double transit_s = 1.0;
  bool stream_transit = true;
  std::optional<ProbePathGenerator> path;
  std::vector<Rigid3d> poses;  // explicit T_world_probe, after the generated ones
  int min_witnesses = 2;
};

// Random hand-eye stations (docs/formats.md "Hand-eye", stations): probe camera centres in front of the
// standing pattern's printed face, the optical axis towards the pattern's centre, tilted and rolled.
struct HandEyeStationGenerator {
  int count = 0;
  double distance_min_m = 0.6;  // from the pattern's centre
  double distance_max_m = 1.5;
  double max_off_axis_rad = 35.0 * std::numbers::pi / 180.0;  // of the position, from the pattern's normal
  double max_tilt_rad = 20.0 * std::numbers::pi / 180.0;      // of the optical axis, from the pattern's centre
  uint64_t seed = 1;                                          // the layout's own seed (not changed by --seed)
};

// The hand-eye phase (docs/registration.md "Hand-eye calibration of T_rig_cam"): the pattern stands still, the
// probe photographs it from stations, the rig still for window_s at each.
struct HandEyePlan {
  std::optional<Rigid3d> pattern_pose;  // T_world_pattern; nullopt = standing upright facing the most witnesses
  std::optional<HandEyeStationGenerator> stations;
  std::vector<Rigid3d> poses;  // explicit T_world_probe, after the generated ones
  double window_s = 1.0;
  double transit_s = 1.0;
};

// The error of the nominal T_rig_cam (studio.yaml) against the truth, like a CAD value's: a rotation of
// rotation_rad about a fixed axis and a translation of translation_m along a fixed direction (deterministic,
// independent of the seed; docs/formats.md "Top level").
struct RigNominalError {
  double rotation_rad = 0.0;
  double translation_m = 0.0;
};

// A spot light as the scenario gives it; k1 from the beam angle is already resolved.
struct ScenarioLamp {
  std::string id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = -Eigen::Vector3d::UnitZ();  // unit
  double k1 = -1.0;                                       // < 0
  double k2 = 1.0;                                        // > 0
  double radius_m = 0.05;
};

// Image sensor noise of the images level, per renderer (units as sim/render/sensor_noise.h says per image).
struct SensorNoiseSpec {
  SensorNoise witness;  // 8-bit DN of the delivered witness frame
  SensorNoise probe;    // linear radiance of the HDR probe image
  SensorNoise bracket;  // linear DN before the response curve of an LDR bracket
};

struct NoiseSpec {
  double pattern_px = 0.1;
  double marker_px = 0.3;
  double blob_centroid_px = 0.1;
  double blob_brightness_rel = 0.01;
  double clock_offset_ns = 0.0;
  double pattern_dropout = 0.0;
  double marker_dropout = 0.0;
  double blob_dropout = 0.0;
  double message_loss = 0.0;
  double T_rig_cam_rotation_rad = 0.0;
  double T_rig_cam_translation_m = 0.0;
  SensorNoiseSpec sensor;
};

enum class HdrFormat { kRadiance, kOpenExr };

struct ProbeExposure {
  std::vector<double> exposure_times_s;    // LDR brackets (images level); empty = HDR only
  std::optional<double> saturation_value;  // linear HDR value at which the shortest exposure clips
  CameraResponse response;                 // of the brackets
  HdrFormat hdr_format = HdrFormat::kRadiance;

  // The linear value above which a blob counts as saturated at features level: saturation_value, else
  // 1/(response.gain·shortest exposure) when brackets are given, else +∞.
  double SaturationRadiance() const;
};

struct Scenario {
  std::string file_name;  // as given to LoadScenario / ParseScenario (for messages and session.yaml)
  std::string name;
  uint64_t seed = 1;
  int64_t start_time_ns = kDefaultStartTimeNs;
  double fps = 10.0;
  double heartbeat_interval_s = 1.0;
  // The studio with true values, as the file's `studio` map (witness_ring cameras not yet added; placed
  // cameras have no T_world_cam yet). Exactly one probe camera (kannala_brandt, params set), a rig with T_rig_cam.
  Studio studio;
  std::optional<WitnessRing> witness_ring;
  std::vector<CameraPlacement> placements;
  CalibrationPlan calibration;
  std::optional<ProbingPlan> probing;
  std::optional<HandEyePlan> hand_eye;
  RigNominalError rig_nominal_error;
  std::vector<ScenarioLamp> lamps;
  NoiseSpec noise;
  ProbeExposure probe_exposure;
  ProbeEnvironment probe_environment;  // panorama unused
  bool radiometric_alpha_known = true;
  // Half the probe lens's field of view: the image circle ends at this field angle θ (radians).
  double probe_max_field_angle_rad = 95.0 * std::numbers::pi / 180.0;
};

// Reads and checks a scenario file; InputError "file:line: field.path: problem" on any problem (also for a
// missing file, with the system's reason). The file name in messages is `path` as given.
Scenario LoadScenario(const std::filesystem::path& path);
// The same from text; `file_name` is the file part of messages and Scenario::file_name.
Scenario ParseScenario(const std::string& yaml_text, const std::string& file_name);

}  // namespace lightcap::sim
