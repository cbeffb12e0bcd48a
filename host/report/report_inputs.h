// What `lightcap report` reads of a session (docs/report.md "Inputs"): lights.json with its measurements and
// covariances, calibration.yaml and its report PNGs, the probe poses, the truth of a simulated session.
#pragma once

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/geometry/rigid3.h"
#include "common/session/truth.h"
#include "host/lights/lights_file.h"
#include "host/report/floor_illuminance.h"

namespace lightcap::report {

// One blob measurement of a light's fall-off (lights.json `observations` with a phi_deg).
struct FalloffObservation {
  double phi_deg = 0.0;
  double intensity = 0.0;  // y = B·d²/C(θ), lights.json units
  bool saturated = false;
};

struct ReportLight {
  lights::LightRecord record;
  std::vector<std::string> problems;
  std::optional<Eigen::Matrix3d> position_covariance_m2;
  std::optional<double> cutoff_sigma_deg, rms_residual;
  std::vector<FalloffObservation> observations;

  // Status ok with a finite position, unit direction, k1 < 0 < k2: the lights the plots and maps draw.
  bool Drawable() const;
  // The light for the illuminance model; only for Drawable() lights.
  SpotLight Spot(double scale) const;
};

struct ReportCamera {
  std::string id, role;
  CameraIntrinsics intrinsics;
  Rigid3d T_world_cam;
  std::optional<double> rms_px;
  std::optional<int> num_observations;
};

struct ReportInputs {
  std::filesystem::path session_dir, lights_file;
  std::string session_name;
  std::vector<ReportLight> lights;
  std::optional<double> candela_per_unit;  // lights.json `photometric`: intensities in candela, the map in lux
  std::string photometric_note;            // "150 lx at 2.5 m on L00's axis", empty without
  bool has_calibration = false;            // out/calibration.yaml exists
  std::vector<ReportCamera> cameras;       // its cameras
  std::vector<std::filesystem::path> calibration_pngs;  // out/calibration_report/*.png, sorted
  std::vector<Eigen::Vector3d> probes;                  // probe centres (world)
  std::string probes_source;                            // "out/probe_poses.yaml", "truth/truth.yaml" or ""
  std::optional<session::Truth> truth;                  // truth/truth.yaml (simulated sessions)
  std::vector<std::string> warnings;                    // lights.json's `warnings`

  // Intensity scale of the maps: candela_per_unit, else 1 (relative).
  double Scale() const { return candela_per_unit.value_or(1.0); }
  // The drawable estimated lights / the true lamps (when truth exists), at Scale().
  std::vector<SpotLight> EstimatedSpots() const;
  std::vector<SpotLight> TrueSpots() const;
};

// Reads every input. InputError naming the file: lights.json missing ("<path>: no lights (run lightcap estimate
// SESSION first)") or malformed, a malformed calibration.yaml, probe_poses.yaml or truth.yaml.
ReportInputs ReadReportInputs(const std::filesystem::path& session_dir, const std::filesystem::path& lights_json);

// The floor area of the illuminance maps: the x–y bounding box of the probes and the cameras, else of the lights,
// grown by 0.5 m on every side (at least 2 m × 2 m).
void FloorArea(const ReportInputs& in, Eigen::Vector2d* lo, Eigen::Vector2d* hi);

}  // namespace lightcap::report
