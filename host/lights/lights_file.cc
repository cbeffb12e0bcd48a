// out/lights.json: the light estimates as JSON (nlohmann), checked finite before writing (the reader:
// lights_file_reader.cc).
#include "host/lights/lights_file.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "common/io/text_file.h"

namespace lightcap::lights {
namespace {

using Json = nlohmann::ordered_json;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

Json Vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json Opt(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

// Every number of the document finite: nlohmann would write NaN as null silently, so a NaN is a bug stopped here.
void CheckFinite(const Json& j, const std::string& path) {
  if (j.is_number_float() && !std::isfinite(j.get<double>()))
    throw std::logic_error("lights.json: refusing to write a non-finite value at " + (path.empty() ? "/" : path));
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      CheckFinite(it.value(), path.empty() ? it.key() : path + "." + it.key());
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) CheckFinite(j[i], path + "[" + std::to_string(i) + "]");
  }
}

Json LightJson(const LightEstimate& l) {
  const TriangulationResult& t = l.triangulation;
  const FalloffResult& f = l.falloff;
  const bool has = f.has_estimate;
  const bool beam = has && f.k1 < 0 && f.k2 > 0;
  Json j;
  j["id"] = l.id;
  j["status"] = FalloffStatusName(l.status);
  j["problems"] = l.problems;
  j["position_m"] = Vec(t.position_m);
  j["position_sigma_m"] = Vec(t.covariance.diagonal().cwiseMax(0.0).cwiseSqrt());
  Json cov = Json::array();
  for (int i = 0; i < 9; ++i) cov.push_back(t.covariance(i / 3, i % 3));
  j["position_covariance_m2"] = cov;
  j["direction"] = has ? Vec(f.direction) : Json(nullptr);
  j["direction_sigma_deg"] = has ? Json(f.direction_sigma_rad * kRadToDeg) : Json(nullptr);
  j["k1"] = has ? Json(f.k1) : Json(nullptr);
  j["k1_sigma"] = has ? Json(std::sqrt(std::max(0.0, f.k_covariance(0, 0)))) : Json(nullptr);
  j["k2"] = has ? Json(f.k2) : Json(nullptr);
  j["k2_sigma"] = has ? Json(std::sqrt(std::max(0.0, f.k_covariance(1, 1)))) : Json(nullptr);
  j["cutoff_half_angle_deg"] = beam ? Json(f.CutoffHalfAngleRad() * kRadToDeg) : Json(nullptr);
  j["cutoff_half_angle_sigma_deg"] = beam ? Json(f.CutoffHalfAngleSigmaRad() * kRadToDeg) : Json(nullptr);
  j["beam_angle_deg"] = beam ? Json(f.BeamAngleRad() * kRadToDeg) : Json(nullptr);
  j["beam_angle_sigma_deg"] = beam ? Json(f.BeamAngleSigmaRad() * kRadToDeg) : Json(nullptr);
  j["intensity_cd"] = Opt(l.intensity_cd);
  j["intensity_sigma_cd"] = Opt(l.intensity_sigma_cd);
  j["num_probes"] = t.rays.size();
  j["num_falloff_samples"] = f.num_samples;
  j["num_saturated"] = f.num_saturated;
  j["num_rejected"] = t.rejected.size();
  j["num_gate_admitted"] = l.num_gate_admitted;
  j["rms_residual"] = has ? Json(f.rms_relative) : Json(nullptr);
  j["ray_rms_deg"] = t.rms_deg;
  j["ray_max_deg"] = t.max_miss_deg;
  j["ray_chi2"] = t.chi2;
  j["ray_dof"] = t.dof;
  j["falloff_chi2"] = has ? Json(f.chi2) : Json(nullptr);
  j["falloff_dof"] = has ? Json(f.dof) : Json(nullptr);
  Json obs = Json::array();
  for (const LightObservation& o : l.observations) {
    Json oj;
    oj["probe_index"] = o.probe_index;
    oj["blob_index"] = o.blob_index;
    oj["theta_deg"] = o.theta_rad * kRadToDeg;
    oj["phi_deg"] = o.phi_rad ? Json(*o.phi_rad * kRadToDeg) : Json(nullptr);
    oj["distance_m"] = o.distance_m;
    oj["intensity"] = o.intensity;
    oj["saturated"] = o.saturated;
    obs.push_back(oj);
  }
  j["observations"] = obs;
  return j;
}

// The rig offset's refinement (docs/formats.md "Light estimates": added keys within version 1); null without it.
Json RigOffsetJson(const LightEstimates& e) {
  if (!e.rig_offset) return nullptr;
  const RigOffsetResult& r = *e.rig_offset;
  const Eigen::Quaterniond& q = r.T_rig_cam.rotation;
  Json sigma = Json::array();
  for (int i = 0; i < 6; ++i) sigma.push_back(std::sqrt(std::max(0.0, r.covariance(i, i))) * (i < 3 ? kRadToDeg : 1.0));
  Json j;
  j["status"] = r.refined ? "refined" : "kept";
  j["reason"] = r.refined ? "" : r.reason;
  j["T_rig_cam"] = {{"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}, {"translation_m", Vec(r.T_rig_cam.translation)}};
  j["pose_sigma"] = sigma;
  j["moved_deg"] = r.increment.head<3>().norm() * kRadToDeg;
  j["moved_mm"] = r.increment.tail<3>().norm() * 1e3;
  j["min_singular_value"] = r.min_singular_value;
  j["prior_systematic_sigma_deg"] = e.prior_systematic_sigma_rad * kRadToDeg;
  return j;
}

}  // namespace

std::string LightsJson(const LightEstimates& e, const LightsFileMeta& meta) {
  Json j;
  j["format"] = kLightsFormat;
  j["blobs"] = meta.blobs;
  j["poses"] = meta.poses;
  j["probe_camera"] = meta.probe_camera;
  j["radiometric_alpha"] = Opt(e.radiometric_alpha);
  j["centroid_sigma_px"] = meta.centroid_sigma_px;
  j["brightness_sigma_rel"] = meta.brightness_sigma_rel;
  j["gate_sigma"] = meta.gate_sigma;
  j["match_angle_deg"] = meta.match_angle_deg;
  j["systematic_sigma_deg"] = e.systematic_sigma_rad * kRadToDeg;
  if (e.photometric) {
    j["photometric"] = {{"light", e.photometric->light_id},
                        {"illuminance_lux", e.photometric->reading.illuminance_lux},
                        {"distance_m", e.photometric->reading.distance_m},
                        {"candela_per_unit", e.photometric->candela_per_unit}};
  } else {
    j["photometric"] = nullptr;
  }
  j["rig_offset"] = RigOffsetJson(e);
  j["num_probes"] = e.num_probes;
  j["num_blobs"] = e.num_blobs;
  j["num_matched_blobs"] = e.num_matched_blobs;
  Json lights = Json::array();
  for (const LightEstimate& l : e.lights) lights.push_back(LightJson(l));
  j["lights"] = lights;
  Json singles = Json::array();
  for (const SingleProbeLight& s : e.single_probe_lights) {
    singles.push_back({{"probe_index", s.probe_index},
                       {"blob_index", s.blob_index},
                       {"centroid_px", {s.centroid_px.x(), s.centroid_px.y()}},
                       {"direction", Vec(s.direction)},
                       {"origin_m", Vec(s.origin_m)},
                       {"brightness_sum", s.brightness_sum},
                       {"saturated", s.saturated}});
  }
  j["single_probe_lights"] = singles;
  j["warnings"] = e.warnings;
  CheckFinite(j, "");
  return j.dump(2) + "\n";
}

void WriteLightsFile(const LightEstimates& estimates, const LightsFileMeta& meta, const std::filesystem::path& path) {
  const std::string text = LightsJson(estimates, meta);  // throws before anything is written
  if (!path.parent_path().empty()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
  }
  WriteTextFileAtomically(path, text);
}

}  // namespace lightcap::lights
