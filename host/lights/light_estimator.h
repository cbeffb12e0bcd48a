// Light estimation of a session at the level of blob measurements (DESIGN §2.3, §2.5; docs/lights.md): rays,
// matching, triangulation, direction and fall-off, photometric scale. The library call behind lightcap estimate.
//
//   const LightEstimates e = EstimateLights(probe_camera, views, blobs, studio.radiometric_alpha, {});
//   WriteLightsFile(e, meta, paths.OutDir() / "lights.json");   // host/lights/lights_file.h
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "common/camera/camera_model.h"
#include "common/session/probe_files.h"
#include "host/lights/blob_matching.h"
#include "host/lights/falloff_fit.h"
#include "host/lights/light_triangulation.h"
#include "host/lights/probe_rays.h"
#include "host/lights/rig_offset.h"

namespace lightcap::lights {

// One lux-meter reading: illuminance on the axis of light `light_id` at `distance_m` from it.
struct PhotometricReading {
  double illuminance_lux = 0.0;  // > 0
  double distance_m = 0.0;       // > 0
  std::string light_id;          // empty: the session's only light
};

struct EstimateOptions {
  double centroid_sigma_px = 0.1;      // σ of each blob centroid coordinate (blobs.yaml states none)
  double brightness_sigma_rel = 0.01;  // σ of B/B
  double gate_sigma = 5.0;             // whitened angular gate of matching and triangulation
  double first_pass_angle_deg = 1.0;   // the matching's first-pass angular floor (blob_matching.h)
  double min_triangulation_angle_deg = 1.0;
  int min_falloff_samples = 6;
  double min_spread_deg = 1.0;
  std::optional<PhotometricReading> photometric;
  bool exhaustive_matching = false;  // the bench's baseline (blob_matching.h)
  // Refine T_rig_cam from the lights with this prior (rig_offset.h, docs/lights.md "Rig offset"): match, solve the
  // lights and the offset jointly, re-match (when the first matching needed a systematic floor) and estimate the
  // lights with the refined offset. The views need T_world_rig and must be composed with the prior's T_rig_cam.
  std::optional<RigOffsetPrior> rig_prior;
  RigOffsetOptions rig_offset;
  bool Check(std::string* why) const;
};

// One blob of a light.
struct LightObservation {
  int probe_index = 0;
  int blob_index = 0;
  double theta_rad = 0.0;
  std::optional<double> phi_rad;  // with a direction
  double distance_m = 0.0;
  double intensity = 0.0;  // y = B·d²/C(θ)
  bool saturated = false;
};

struct LightEstimate {
  std::string id;  // "L00", … in position order
  FalloffStatus status = FalloffStatus::kDegenerate;
  std::vector<std::string> problems;
  TriangulationResult triangulation;  // position_m, covariance, rays, χ²
  int num_gate_admitted = 0;          // rays the matching's final gate gave the light (used + rejected)
  FalloffResult falloff;              // direction, k1, k2 and σs when falloff.has_estimate
  std::optional<double> intensity_cd, intensity_sigma_cd;
  std::vector<LightObservation> observations;
};

struct SingleProbeLight {
  int probe_index = 0;
  int blob_index = 0;
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double brightness_sum = 0.0;
  bool saturated = false;
};

struct PhotometricScale {
  PhotometricReading reading;
  std::string light_id;           // the reference light
  double candela_per_unit = 0.0;  // s = E·d²/k2_ref
};

struct LightEstimates {
  std::vector<LightEstimate> lights;
  std::vector<SingleProbeLight> single_probe_lights;
  std::vector<std::string> warnings;
  std::optional<double> radiometric_alpha;  // as given (nullopt: α = 0 was used)
  std::optional<PhotometricScale> photometric;
  int num_probes = 0;  // views that took part
  int num_blobs = 0;
  int num_matched_blobs = 0;
  MatchingStats matching;
  double first_pass_angle_deg = 0.0;  // the option used
  double systematic_sigma_rad = 0.0;  // the final gate's systematic floor (Matching::systematic_sigma_rad)
  // With EstimateOptions::rig_prior: the refinement (refined or kept, with its observability) and the first
  // matching's systematic floor, with the prior's T_rig_cam.
  std::optional<RigOffsetResult> rig_offset;
  double prior_systematic_sigma_rad = 0.0;
  int NumNotOk() const;
};

// Estimates every light. InputError for bad options, a blob outside the camera's domain, a photometric reading
// naming no light (or none given with several lights), or a reference light without a fall-off.
LightEstimates EstimateLights(const CameraIntrinsics& probe_camera, const std::vector<ProbeView>& views,
                              const session::ProbeBlobs& blobs, std::optional<double> radiometric_alpha,
                              const EstimateOptions& options);

}  // namespace lightcap::lights
