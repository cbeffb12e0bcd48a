// Reading a session for lightcap report (docs/report.md "Inputs").
#include "host/report/report_inputs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "common/base/error.h"
#include "common/io/calibration_file.h"
#include "common/io/text_file.h"
#include "common/session/session_folder.h"
#include "common/studio/studio.h"
#include "host/calib/calibration_report.h"
#include "host/lights/probe_views.h"
#include "host/register/probe_registration.h"

namespace lightcap::report {
namespace {

using Json = nlohmann::json;

std::optional<double> Number(const Json& o, const char* key) {
  if (!o.contains(key) || !o[key].is_number()) return std::nullopt;
  const double v = o[key].get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

// The parts of lights.json that ReadLightsFile does not keep (it has checked the file's format already).
void ReadExtras(const std::filesystem::path& path, ReportInputs* in) {
  const Json j = Json::parse(ReadTextFile(path));
  if (j.contains("photometric") && j["photometric"].is_object()) {
    const Json& p = j["photometric"];
    in->candela_per_unit = Number(p, "candela_per_unit");
    const auto e = Number(p, "illuminance_lux"), d = Number(p, "distance_m");
    if (e && d) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), "%.1f lx at %.2f m on %s's axis", *e, *d,
                    p.contains("light") && p["light"].is_string() ? p["light"].get<std::string>().c_str() : "?");
      in->photometric_note = buf;
    }
    if (in->candela_per_unit && !(*in->candela_per_unit > 0)) in->candela_per_unit.reset();
  }
  if (j.contains("warnings") && j["warnings"].is_array())
    for (const Json& w : j["warnings"])
      if (w.is_string()) in->warnings.push_back(w.get<std::string>());
  const Json& lights = j["lights"];
  for (std::size_t i = 0; i < lights.size() && i < in->lights.size(); ++i) {
    const Json& l = lights[i];
    ReportLight& r = in->lights[i];
    if (l.contains("problems") && l["problems"].is_array())
      for (const Json& p : l["problems"])
        if (p.is_string()) r.problems.push_back(p.get<std::string>());
    if (l.contains("position_covariance_m2") && l["position_covariance_m2"].is_array() &&
        l["position_covariance_m2"].size() == 9) {
      Eigen::Matrix3d c;
      bool finite = true;
      for (int k = 0; k < 9; ++k) {
        const Json& v = l["position_covariance_m2"][k];
        finite = finite && v.is_number() && std::isfinite(v.get<double>());
        c(k / 3, k % 3) = finite ? v.get<double>() : 0.0;
      }
      if (finite) r.position_covariance_m2 = 0.5 * (c + c.transpose());
    }
    r.cutoff_sigma_deg = Number(l, "cutoff_half_angle_sigma_deg");
    r.rms_residual = Number(l, "rms_residual");
    if (l.contains("observations") && l["observations"].is_array())
      for (const Json& o : l["observations"]) {
        const auto phi = Number(o, "phi_deg"), y = Number(o, "intensity");
        if (!phi || !y) continue;
        r.observations.push_back(
            {*phi, *y, o.contains("saturated") && o["saturated"].is_boolean() && o["saturated"].get<bool>()});
      }
  }
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

bool ReportLight::Drawable() const {
  const lights::LightRecord& r = record;
  return r.status == "ok" && r.position_m && Finite(*r.position_m) && r.direction && Finite(*r.direction) &&
         r.direction->norm() > 0.5 && r.k1 && r.k2 && *r.k1 < 0 && *r.k2 > 0 && std::isfinite(*r.k1) &&
         std::isfinite(*r.k2);
}

SpotLight ReportLight::Spot(double scale) const {
  return {record.id, *record.position_m, record.direction->normalized(), *record.k1, *record.k2, scale};
}

std::vector<SpotLight> ReportInputs::EstimatedSpots() const {
  std::vector<SpotLight> s;
  for (const ReportLight& l : lights)
    if (l.Drawable()) s.push_back(l.Spot(Scale()));
  return s;
}

std::vector<SpotLight> ReportInputs::TrueSpots() const {
  std::vector<SpotLight> s;
  if (truth)
    for (const session::TruthLamp& t : truth->lamps)
      s.push_back({t.id, t.position_m, t.direction.normalized(), t.k1, t.k2, Scale()});
  return s;
}

ReportInputs ReadReportInputs(const std::filesystem::path& session_dir, const std::filesystem::path& lights_json) {
  const session::SessionPaths paths(session_dir);
  if (!std::filesystem::exists(lights_json))
    throw InputError(lights_json.string() + ": no lights (run lightcap estimate SESSION first)");
  ReportInputs in;
  in.session_dir = session_dir;
  in.lights_file = lights_json;
  in.session_name = std::filesystem::absolute(session_dir).lexically_normal().filename().string();
  if (in.session_name.empty()) in.session_name = session_dir.string();
  if (std::filesystem::exists(paths.SessionYaml())) {
    const std::string name = session::ReadSessionInfo(paths.SessionYaml()).name;
    if (!name.empty()) in.session_name = name;
  }
  for (const lights::LightRecord& r : lights::ReadLightsFile(lights_json)) in.lights.push_back({r, {}, {}, {}, {}, {}});
  try {
    ReadExtras(lights_json, &in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(lights_json.string() + ": " + e.what());
  }

  const std::filesystem::path calibration = paths.OutDir() / calib::kCalibrationFile;
  if (std::filesystem::exists(calibration)) {
    in.has_calibration = true;
    for (const CalibratedCamera& c : ReadCalibrationFile(calibration).cameras)
      in.cameras.push_back(
          {c.id, std::string(CameraRoleName(c.role)), c.intrinsics, c.T_world_cam, c.rms_px, c.num_observations});
    const std::filesystem::path pngs = paths.OutDir() / calib::kCalibrationReportDir;
    if (std::filesystem::is_directory(pngs))
      for (const auto& e : std::filesystem::directory_iterator(pngs))
        if (e.is_regular_file() && e.path().extension() == ".png") in.calibration_pngs.push_back(e.path());
    std::sort(in.calibration_pngs.begin(), in.calibration_pngs.end());
  }

  if (std::filesystem::exists(paths.TruthYaml())) in.truth = session::ReadTruth(paths.TruthYaml());
  const std::filesystem::path poses = paths.OutDir() / reg::kProbePosesFile;
  if (std::filesystem::exists(poses)) {
    for (const lights::ProbeView& v : lights::ReadProbePosesFile(poses).views)
      in.probes.push_back(v.T_world_cam.translation);
    in.probes_source = "out/" + std::string(reg::kProbePosesFile);
  } else if (in.truth) {
    for (const session::TruthProbe& p : in.truth->probes) in.probes.push_back(p.T_world_probe.translation);
    in.probes_source = "truth/truth.yaml";
  }
  return in;
}

void FloorArea(const ReportInputs& in, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  std::vector<Eigen::Vector2d> points;
  for (const Eigen::Vector3d& p : in.probes) points.push_back(p.head<2>());
  for (const ReportCamera& c : in.cameras) points.push_back(c.T_world_cam.translation.head<2>());
  if (points.empty())
    for (const ReportLight& l : in.lights)
      if (l.Drawable()) points.push_back(l.record.position_m->head<2>());
  *lo = Eigen::Vector2d::Constant(-1.0);
  *hi = Eigen::Vector2d::Constant(1.0);
  if (points.empty()) return;
  *lo = *hi = points.front();
  for (const Eigen::Vector2d& p : points) {
    *lo = lo->cwiseMin(p);
    *hi = hi->cwiseMax(p);
  }
  const Eigen::Vector2d centre = 0.5 * (*lo + *hi);
  const Eigen::Vector2d half = (0.5 * (*hi - *lo)).array() + 0.5;
  *lo = centre - half.cwiseMax(Eigen::Vector2d::Constant(1.0));
  *hi = centre + half.cwiseMax(Eigen::Vector2d::Constant(1.0));
}

}  // namespace lightcap::report
