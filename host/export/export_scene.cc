// The scene the exporters write (docs/exports.md).
#include "host/export/export_scene.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <variant>

#include "common/base/error.h"
#include "common/io/calibration_file.h"
#include "common/session/session_folder.h"
#include "common/studio/studio.h"
#include "host/calib/calibration_report.h"
#include "host/lights/lights_file.h"
#include "host/lights/probe_views.h"
#include "host/register/probe_registration.h"

namespace lightcap::exporter {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Pinhole projection (Brown–Conrady or rational): exported as a perspective camera.
bool IsPinhole(const CameraIntrinsics& c) { return !std::holds_alternative<KannalaBrandt>(c.model); }

// The light as exported, or nullopt with *why when lights.json lacks a number the export needs.
std::optional<ExportLight> ToExportLight(const lights::LightRecord& r, bool photometric, std::string* why) {
  if (r.status != "ok") {
    *why = "status '" + r.status + "'";
    return std::nullopt;
  }
  if (!r.position_m || !r.direction || !r.k1 || !r.k2 || !(*r.k2 > 0) || !(*r.k1 < 0)) {
    *why = "no position, direction or fall-off";
    return std::nullopt;
  }
  if (photometric && !r.intensity_cd) {
    *why = "no intensity_cd while other lights have one";
    return std::nullopt;
  }
  ExportLight l;
  l.id = r.id;
  l.position_m = *r.position_m;
  l.position_sigma_m = r.position_sigma_m.value_or(Eigen::Vector3d::Zero());
  l.direction = r.direction->normalized();
  l.direction_sigma_deg = r.direction_sigma_deg.value_or(0.0);
  l.k1 = *r.k1;
  l.k1_sigma = r.k1_sigma.value_or(0.0);
  l.k2 = *r.k2;
  l.k2_sigma = r.k2_sigma.value_or(0.0);
  l.cutoff_rad = std::sqrt(-l.k2 / l.k1);
  l.beam_angle_deg = r.beam_angle_deg.value_or(2.0 * std::sqrt(-l.k2 / (2.0 * l.k1)) / kDeg);
  l.beam_angle_sigma_deg = r.beam_angle_sigma_deg.value_or(0.0);
  l.intensity = photometric ? *r.intensity_cd : l.k2;
  l.intensity_sigma = photometric ? r.intensity_sigma_cd.value_or(0.0) : l.k2_sigma;
  l.num_probes = r.num_probes;
  l.cone = FitSpotCone(l.cutoff_rad);
  try {
    CheckFinite(l);
  } catch (const std::logic_error& e) {
    *why = e.what();
    return std::nullopt;
  }
  return l;
}

}  // namespace

double ExportLight::IntensityAt(double phi_rad) const { return intensity * QuadraticFalloff(phi_rad, cutoff_rad); }

void CheckFinite(const ExportLight& l) {
  const auto check = [&](double v, const char* field) {
    if (!std::isfinite(v)) throw std::logic_error(l.id + ": " + field + " is not finite");
  };
  for (int k = 0; k < 3; ++k) {
    check(l.position_m[k], "position_m");
    check(l.position_sigma_m[k], "position_sigma_m");
    check(l.direction[k], "direction");
  }
  check(l.direction_sigma_deg, "direction_sigma_deg");
  check(l.k1, "k1");
  check(l.k1_sigma, "k1_sigma");
  check(l.k2, "k2");
  check(l.k2_sigma, "k2_sigma");
  check(l.cutoff_rad, "cutoff_half_angle");
  check(l.beam_angle_deg, "beam_angle_deg");
  check(l.beam_angle_sigma_deg, "beam_angle_sigma_deg");
  check(l.intensity, "intensity");
  check(l.intensity_sigma, "intensity_sigma");
  check(l.cone.inner_rad, "inner cone");
  check(l.cone.outer_rad, "outer cone");
  check(l.cone.rms, "cone fit rms");
}

ExportScene ReadExportScene(const std::filesystem::path& session_dir, const std::filesystem::path& lights_json) {
  const session::SessionPaths paths(session_dir);
  if (!std::filesystem::exists(lights_json))
    throw InputError(lights_json.string() + ": no lights (run lightcap estimate SESSION first)");
  const std::vector<lights::LightRecord> records = lights::ReadLightsFile(lights_json);
  ExportScene scene;
  scene.session_name = session_dir.filename().string();
  if (std::filesystem::exists(paths.SessionYaml())) scene.session_name = session::ReadSessionInfo(paths.SessionYaml()).name;
  // Photometric when every ok light has a candela value (estimate --lux scales them all).
  bool any_ok = false;
  scene.photometric = true;
  for (const lights::LightRecord& r : records)
    if (r.status == "ok") {
      any_ok = true;
      scene.photometric = scene.photometric && r.intensity_cd.has_value();
    }
  scene.photometric = scene.photometric && any_ok;
  for (const lights::LightRecord& r : records) {
    std::string why;
    if (std::optional<ExportLight> l = ToExportLight(r, scene.photometric, &why)) {
      scene.lights.push_back(*l);
    } else {
      ++scene.lights_left_out;
      scene.warnings.push_back("light " + r.id + " left out: " + why);
    }
  }

  const std::filesystem::path calibration = paths.OutDir() / calib::kCalibrationFile;
  if (std::filesystem::exists(calibration)) {
    for (const CalibratedCamera& c : ReadCalibrationFile(calibration).cameras)
      if (IsPinhole(c.intrinsics))
        scene.cameras.push_back({c.id, std::string(CameraRoleName(c.role)), c.intrinsics, c.T_world_cam});
  } else if (std::filesystem::exists(paths.StudioYaml())) {
    const Studio studio = session::ReadSessionStudio(paths);
    for (const StudioCamera& c : studio.cameras)
      if (c.T_world_cam && IsPinhole(c.intrinsics) && !c.intrinsics.params.empty())
        scene.cameras.push_back({c.id, std::string(CameraRoleName(c.role)), c.intrinsics, *c.T_world_cam});
  }
  if (scene.cameras.empty())
    scene.warnings.push_back("no calibrated cameras (run lightcap calibrate SESSION): the export has lights only");

  const std::filesystem::path poses = paths.OutDir() / reg::kProbePosesFile;
  if (std::filesystem::exists(poses))
    for (const lights::ProbeView& v : lights::ReadProbePosesFile(poses).views)
      scene.probes.push_back({v.probe_index, v.T_world_cam});
  return scene;
}

}  // namespace lightcap::exporter
