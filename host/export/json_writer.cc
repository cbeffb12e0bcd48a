// lights_export.json writer (docs/exports.md "lights_export.json").
#include "host/export/json_writer.h"

#include <nlohmann/json.hpp>
#include <numbers>

#include "common/io/text_file.h"

namespace lightcap::exporter {

std::string ExportJsonText(const ExportScene& scene) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  const auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json j;
  j["format"] = kExportJsonFormat;
  j["session"] = scene.session_name;
  j["frame"] = "lightcap world: metres, z up";
  j["intensity_units"] = scene.photometric ? "candela" : "relative";
  j["lights"] = nlohmann::json::array();
  for (const ExportLight& l : scene.lights) {
    CheckFinite(l);
    nlohmann::json o;
    o["id"] = l.id;
    o["position_m"] = vec(l.position_m);
    o["position_sigma_m"] = vec(l.position_sigma_m);
    o["direction"] = vec(l.direction);
    o["direction_sigma_deg"] = l.direction_sigma_deg;
    o["k1"] = l.k1;
    o["k2"] = l.k2;
    o["cutoff_half_angle_deg"] = l.cutoff_rad / kDeg;
    o["beam_angle_deg"] = l.beam_angle_deg;
    o["intensity"] = l.intensity;
    o["intensity_sigma"] = l.intensity_sigma;
    o["inner_cone_deg"] = l.cone.inner_rad / kDeg;
    o["outer_cone_deg"] = l.cone.outer_rad / kDeg;
    o["cone_fit_rms"] = l.cone.rms;
    o["usd_cone_softness"] = (l.cone.outer_rad - l.cone.inner_rad) / l.cone.outer_rad;
    j["lights"].push_back(o);
  }
  j["warnings"] = scene.warnings;
  return j.dump(2) + "\n";
}

void WriteExportJson(const ExportScene& scene, const std::filesystem::path& path) {
  WriteTextFileAtomically(path, ExportJsonText(scene));
}

}  // namespace lightcap::exporter
