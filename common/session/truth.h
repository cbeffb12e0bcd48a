// Ground truth of a simulated session, truth/truth.yaml (format lightcap.truth/1, docs/formats.md "Ground truth").
//
// Everything the simulator knows: true camera intrinsics and poses, pattern view poses, rig and probe poses per
// capture, lamps. World frame = the floor view's pattern frame (DESIGN §3); poses T_a_b map frame b to frame a
// (Rigid3d); metres and radians here, degrees in the file. Timestamps are the host's (true) clock, ns.
// Doubles are written with 17 significant digits, so ReadTruth(WriteTruth(t)) == t bit for bit, except that a
// quaternion with w < 0 comes back as −q (the same rotation; files hold w ≥ 0).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/studio/studio.h"

namespace lightcap::session {

inline constexpr std::string_view kTruthFormat = "lightcap.truth/1";

struct TruthCamera {
  std::string id;
  CameraRole role = CameraRole::kWitness;
  std::string unit_id;                 // witness cameras; empty otherwise
  CameraIntrinsics intrinsics;         // complete (params set)
  std::optional<Rigid3d> T_world_cam;  // camera → world; nullopt for the probe camera (it moves)
  int64_t clock_offset_ns = 0;         // unit clock − host clock; 0 without a unit
};

struct TruthView {
  int index = 0;
  int64_t timestamp_ns = 0;  // host clock when the view was shown
  bool floor = false;        // the floor reference view: T_world_pattern = CalibrationPattern::FloorViewPose()
  Rigid3d T_world_pattern;
  std::vector<std::string> seen_by;  // camera ids that saw every pattern point
};

struct TruthProbe {
  int index = 0;
  int64_t capture_timestamp_ns = 0;  // host clock at the shutter
  int64_t window_begin_ns = 0;       // the rig stands still in [window_begin_ns, window_end_ns]
  int64_t window_end_ns = 0;
  Rigid3d T_world_rig;
  Rigid3d T_world_probe;                 // = T_world_rig · T_rig_cam
  std::vector<std::string> rig_seen_by;  // witness cameras that see ≥ 3 markers
  std::vector<std::string> lamps_seen;   // lamps whose blob is in the image, in lamp order
  std::vector<std::string> blob_lamps;   // features level: lamp id of each blob of blobs.yaml, in its order
};

// The hand-eye phase (docs/registration.md "Hand-eye calibration of T_rig_cam"): the pattern standing still and
// the probe's stations. A station is written like a probe capture (TruthProbe) without lamps_seen/blob_lamps.
struct TruthHandEye {
  int64_t begin_ns = 0;  // PHASE_HAND_EYE begin and end (host clock)
  int64_t end_ns = 0;
  Rigid3d T_world_pattern;
  std::vector<std::string> pattern_seen_by;  // witness cameras that see the whole pattern
  std::vector<TruthProbe> stations;          // index = station index of handeye/captures.yaml
  // Per station, whether the probe camera sees the whole pattern (the stations' `probe_sees_pattern`).
  std::vector<bool> probe_sees_pattern;
};

// A spot light (DESIGN §2.5): I(φ) = k1·φ² + k2 for φ < φ0 = √(−k2/k1), 0 beyond; φ = ∠(direction, P − L).
struct TruthLamp {
  std::string id;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // L, world
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit beam axis, world
  double k1 = -1.0;                                      // < 0, linear·m²/rad²
  double k2 = 1.0;                                       // > 0, linear·m² (peak intensity)
  double radius_m = 0.05;

  // I(φ), φ in radians; 0 from the cut-off on.
  double Intensity(double phi_rad) const;
  // φ0 = √(−k2/k1), radians: where I reaches 0.
  double CutoffHalfAngleRad() const;
  // Full angle at 50 % of the peak: 2·√(−k2/(2·k1)), radians (DESIGN §2.5, the lighting industry's beam angle).
  double BeamAngleRad() const;
  // k1 for a peak k2 and a full beam angle (radians) at 50 %: −k2/(2·(beam/2)²).
  static double K1FromBeamAngle(double k2, double beam_angle_rad);
};

struct Truth {
  std::string scenario;  // scenario file name
  uint64_t seed = 0;
  std::vector<TruthCamera> cameras;
  CalibrationPattern pattern;
  Rigid3d T_rig_cam;               // probe camera → rig, true
  double radiometric_alpha = 0.0;  // true α of C(θ) = αθ² + 1, 1/rad²
  std::vector<TruthView> views;
  std::vector<TruthProbe> probes;
  std::vector<TruthLamp> lamps;
  std::optional<TruthHandEye> hand_eye;  // scenarios with a hand_eye section

  const TruthCamera* FindCamera(std::string_view id) const;  // nullptr when absent
  const TruthLamp* FindLamp(std::string_view id) const;      // nullptr when absent
};

std::string TruthToYaml(const Truth& truth);
Truth ParseTruth(const std::string& yaml_text, const std::string& file_name_for_errors);
Truth ReadTruth(const std::filesystem::path& path);
void WriteTruth(const Truth& truth, const std::filesystem::path& path);

}  // namespace lightcap::session
