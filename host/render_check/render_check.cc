// lightcap render-check: preparing Blender's job (host/render_check/render_check.h).
#include "host/render_check/render_check.h"

#include <unistd.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "host/export/export_scene.h"
#include "host/export/gltf_writer.h"
#include "host/export/ies_writer.h"
#include "host/report/report_inputs.h"

namespace lightcap::render_check {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

// The truth lamps as export lights: the same cone fit and intensity convention as the estimate's export.
exporter::ExportScene TruthScene(const exporter::ExportScene& estimated, const session::Truth& truth, double scale) {
  exporter::ExportScene s;
  s.session_name = estimated.session_name + " (truth)";
  s.photometric = estimated.photometric;
  s.cameras = estimated.cameras;
  for (const session::TruthLamp& lamp : truth.lamps) {
    exporter::ExportLight l;
    l.id = lamp.id;
    l.position_m = lamp.position_m;
    l.direction = lamp.direction.normalized();
    l.k1 = lamp.k1;
    l.k2 = lamp.k2;
    l.cutoff_rad = lamp.CutoffHalfAngleRad();
    l.beam_angle_deg = lamp.BeamAngleRad() / kDeg;
    l.intensity = lamp.k2 * scale;
    l.num_probes = 0;
    l.cone = exporter::FitSpotCone(l.cutoff_rad);
    s.lights.push_back(l);
  }
  return s;
}

std::vector<RenderCheckJob::ConeLight> Cones(const exporter::ExportScene& s) {
  std::vector<RenderCheckJob::ConeLight> out;
  for (const exporter::ExportLight& l : s.lights)
    out.push_back({l.id, l.position_m, l.direction, l.intensity, l.cone.inner_rad, l.cone.outer_rad});
  return out;
}

// The brightest floor point of the model on a 5 cm grid of the floor view.
Eigen::Vector2d BrightestPoint(const std::vector<report::SpotLight>& lights, const report::FloorGrid& floor) {
  Eigen::Vector2d best(floor.x0_m + floor.Width() / 2, floor.y0_m + floor.Height() / 2);
  double best_e = -1.0;
  for (double y = floor.y0_m + 0.5; y < floor.y0_m + floor.Height() - 0.5; y += 0.05)
    for (double x = floor.x0_m + 0.5; x < floor.x0_m + floor.Width() - 0.5; x += 0.05) {
      const double e = report::Illuminance(lights, {x, y, 0.0});
      if (e > best_e) {
        best_e = e;
        best = {x, y};
      }
    }
  return best;
}

json BallsJson(const RenderCheckOptions& o, const Eigen::Vector2d& at, const Eigen::Vector3d& camera_right) {
  Eigen::Vector2d side(camera_right.x(), camera_right.y());
  side = side.norm() > 1e-6 ? side.normalized() : Eigen::Vector2d(1, 0);
  const double gap = 1.5 * o.ball_radius_m + 0.1;
  const Eigen::Vector2d grey = at - gap * side, chrome = at + gap * side;
  return json::array({{{"id", "grey"}, {"material", "diffuse"}, {"albedo", o.grey_albedo},
                       {"centre_m", {grey.x(), grey.y(), o.ball_radius_m}}, {"radius_m", o.ball_radius_m}},
                      {{"id", "chrome"}, {"material", "mirror"}, {"albedo", o.chrome_reflectance},
                       {"centre_m", {chrome.x(), chrome.y(), o.ball_radius_m}}, {"radius_m", o.ball_radius_m}}});
}

bool Executable(const fs::path& p) { return fs::is_regular_file(p) && ::access(p.c_str(), X_OK) == 0; }

}  // namespace

bool RenderCheckOptions::Check(std::string* why) const {
  const auto bad = [why](const std::string& m) {
    *why = m;
    return false;
  };
  if (timeout_s < 1) return bad("--timeout must be ≥ 1 s");
  if (samples < 1 || samples > 4096) return bad("--samples must be in [1, 4096]");
  if (floor_pixels < 16 || floor_pixels > 4000) return bad("--floor-pixels must be in [16, 4000]");
  if (view_width < 16 || view_width > 8000) return bad("--view-width must be in [16, 8000]");
  if (!(floor_albedo > 0 && floor_albedo <= 1)) return bad("floor albedo must be in (0, 1]");
  if (!(ball_radius_m > 0)) return bad("ball radius must be > 0 m");
  if (!(light_radius_m >= 0)) return bad("--light-radius must be ≥ 0 m");
  for (const std::string& p : paths)
    if (p != "gltf" && p != "ies") return bad("--paths: unknown path '" + p + "' (known: gltf, ies)");
  if (paths.empty()) return bad("--paths: none given");
  return true;
}

fs::path FindRenderCheckScript() {
  const fs::path exe_dir = fs::read_symlink("/proc/self/exe").parent_path();
  const std::vector<fs::path> places{exe_dir / "render_check.py", fs::path(LIGHTCAP_RENDER_CHECK_SCRIPT)};
  for (const fs::path& p : places)
    if (fs::is_regular_file(p)) return p;
  std::string list;
  for (const fs::path& p : places) list += (list.empty() ? "" : ", ") + p.string();
  throw InputError("render_check.py: not found (looked in " + list + ")");
}

fs::path FindBlender(const fs::path& blender) {
  static const std::string kInstall =
      " (install it: apt-get install --no-install-recommends blender python3-numpy; or pass --blender PATH)";
  if (blender.string().find('/') != std::string::npos) {
    if (Executable(blender)) return blender;
    throw InputError(blender.string() + ": no such executable" + kInstall);
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && Executable(fs::path(dir) / blender)) return fs::path(dir) / blender;
  throw InputError(blender.string() + ": not found on PATH" + kInstall);
}

RenderCheckJob PrepareRenderCheck(const fs::path& session_dir, const RenderCheckOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw InputError(why);
  RenderCheckJob job;
  job.session_dir = session_dir;
  job.options = options;
  job.blender = FindBlender(options.blender);  // first: without Blender nothing else matters
  const fs::path out = session_dir / "out";
  const fs::path gltf = out / "lights.gltf", ies_dir = out / "ies";
  const report::ReportInputs in = report::ReadReportInputs(session_dir, out / "lights.json");
  if (!fs::is_regular_file(gltf)) throw InputError(gltf.string() + ": no glTF export (run lightcap export SESSION first)");
  const bool want_ies = std::find(options.paths.begin(), options.paths.end(), "ies") != options.paths.end();
  if (want_ies && !fs::is_directory(ies_dir))
    throw InputError(ies_dir.string() + ": no IES export (run lightcap export SESSION first, or pass --paths gltf)");
  job.script = options.script.empty() ? FindRenderCheckScript() : options.script;
  if (!fs::is_regular_file(job.script)) throw InputError(job.script.string() + ": no such script");

  const exporter::ExportScene scene = exporter::ReadExportScene(session_dir, out / "lights.json");
  if (scene.lights.empty()) throw InputError((out / "lights.json").string() + ": no ok light to render");
  job.out_dir = options.out_dir.empty() ? out / kRenderCheckDir : fs::absolute(options.out_dir);
  // Emptied first, but only a folder a previous check wrote (its job.json) or an empty one.
  if (fs::exists(job.out_dir) && !fs::is_empty(job.out_dir) && !fs::exists(job.out_dir / "job.json"))
    throw InputError(job.out_dir.string() + ": not empty and not a render-check folder (no job.json): choose another --out");
  fs::remove_all(job.out_dir);
  fs::create_directories(job.out_dir);
  job.job_file = job.out_dir / "job.json";
  job.log_file = job.out_dir / "blender.log";
  job.result_file = job.out_dir / "result.json";
  job.photometric = scene.photometric;
  job.estimated_model = in.EstimatedSpots();
  job.estimated_cones = Cones(scene);

  Eigen::Vector2d lo, hi;
  report::FloorArea(in, &lo, &hi);
  const double cell = std::max(hi.x() - lo.x(), hi.y() - lo.y()) / options.floor_pixels;
  job.floor = report::MakeFloorGrid(lo, hi, cell, options.floor_pixels);

  json sets = json::array();
  const auto paths = json(options.paths);
  sets.push_back({{"id", "estimated"}, {"gltf", gltf.string()}, {"ies_dir", ies_dir.string()}, {"paths", paths}});
  if (options.truth && in.truth) {
    const exporter::ExportScene truth = TruthScene(scene, *in.truth, in.Scale());
    const fs::path dir = job.out_dir / "truth";
    fs::create_directories(dir / "ies");
    exporter::WriteGltf(truth, dir / "lights.gltf");
    exporter::WriteIesFiles(truth, dir / "ies");
    sets.push_back({{"id", "truth"}, {"gltf", (dir / "lights.gltf").string()}, {"ies_dir", (dir / "ies").string()},
                    {"paths", paths}});
    job.truth_model = in.TrueSpots();
    job.truth_cones = Cones(truth);
    job.has_truth = true;
  }
  json j = {{"format", "lightcap.render_check_job/1"},
            {"out_dir", job.out_dir.string()},
            {"samples", options.samples},
            {"seed", options.seed},
            {"light_radius_m", options.light_radius_m},
            {"floor",
             {{"albedo", options.floor_albedo},
              {"centre_m", {job.floor.x0_m + job.floor.Width() / 2, job.floor.y0_m + job.floor.Height() / 2}},
              {"size_m", {job.floor.Width(), job.floor.Height()}},
              {"pixels", {job.floor.nx, job.floor.ny}}}},
            {"sets", sets}};
  for (const exporter::ExportCamera& c : scene.cameras) {
    if (c.role != "principal") continue;
    const double* p = c.intrinsics.params.data();  // fx fy cx cy
    const int w = options.view_width;
    const int h = static_cast<int>(std::lround(w * (c.intrinsics.height * p[0]) / (c.intrinsics.width * p[1])));
    j["view"] = {{"camera", c.id}, {"size_px", {w, h}}};
    const Eigen::Vector3d right = c.T_world_cam.rotation * Eigen::Vector3d::UnitX();
    j["balls"] = BallsJson(options, BrightestPoint(job.estimated_model, job.floor), right);
    job.has_view = true;
    break;
  }
  WriteTextFileAtomically(job.job_file, j.dump(1) + "\n");
  return job;
}

std::vector<std::string> BlenderArgs(const RenderCheckJob& job) {
  return {"-b", "--factory-startup", "--python-exit-code", "1", "--python", job.script.string(), "--",
          job.job_file.string()};
}

std::string BlenderFailureLine(const fs::path& log_file) {
  std::ifstream in(log_file);
  std::string line, last, script_line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line.rfind("render_check.py: ", 0) == 0) script_line = line;
    if (line != "Blender quit") last = line;
  }
  return script_line.empty() ? last : script_line;
}

}  // namespace lightcap::render_check
