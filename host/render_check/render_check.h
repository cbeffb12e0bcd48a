// lightcap render-check: the exported lights rendered by a real renderer (Blender 3.4's glTF importer and Cycles,
// docs/exports.md "Render check in Blender"), against the truth lamps of a simulated session rendered the same way
// and against lightcap's own illuminance model (docs/report.md "Illuminance model").
//
//   RenderCheckOptions options;                         // blender on PATH, 1 sample, 200 floor pixels
//   const RenderCheckSummary s = RunRenderCheck(session_dir, options);
//   // s.floor["gltf"].vs_truth.rms_relative, s.points["ies"].max_abs_relative, ...
//
// The Python that runs inside Blender is host/render_check/render_check.py, installed beside the lightcap binary.
// Outputs in SESSION/out/render_check/: the renders (linear EXR, one per light set, path and view, the lights
// summed), their previews and difference images (PNG), render_check.json (every figure below), blender.log.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "host/report/floor_illuminance.h"

namespace lightcap::render_check {

inline constexpr const char* kRenderCheckDir = "render_check";
inline constexpr const char* kRenderCheckFile = "render_check.json";
inline constexpr const char* kRenderCheckFormat = "lightcap.render_check/1";

struct RenderCheckOptions {
  std::filesystem::path blender = "blender";  // looked up on PATH when it has no '/'
  std::filesystem::path script;               // empty: FindRenderCheckScript()
  int timeout_s = 300;                        // Blender's whole run
  int samples = 1;                            // Cycles samples per pixel (noise-free at 1: see the .py's header)
  int seed = 0;                               // Cycles' seed
  int floor_pixels = 200;                     // the floor view's longer side
  int view_width = 480;                       // the principal camera's view, pixels across
  double floor_albedo = 0.5;
  double grey_albedo = 0.18;                  // the on-set grey ball
  double chrome_reflectance = 0.9;            // the chrome ball (a sharp mirror)
  double ball_radius_m = 0.15;
  double light_radius_m = 0.0;                // Blender light radius after import (KHR_lights_punctual: points)
  std::vector<std::string> paths{"gltf", "ies"};
  bool truth = true;                          // also render the truth lamps (simulated sessions)
  std::filesystem::path out_dir;              // empty: SESSION/out/render_check (emptied first)

  bool Check(std::string* why) const;
};

// One imported light against the exported one.
struct ImportedLight {
  std::string id;
  bool found = false;
  double position_error_m = 0.0;
  double direction_error_deg = 0.0;
  double outer_cone_error_deg = 0.0, inner_cone_error_deg = 0.0;
  double energy_w = 0.0, expected_energy_w = 0.0;  // BlenderWattsFromCandela(intensity)
  double imported_radius_m = 0.0;                  // what the importer left (Blender's default 0.25 m)
};

// Two images over a mask: (a − b)/b where b ≥ min_fraction of its peak.
struct ImageDifference {
  int pixels = 0;
  double rms_relative = 0.0, max_abs_relative = 0.0, mean_relative = 0.0;
};

// The floor render's illuminance at sample points against a model.
struct PointCheck {
  std::string model;  // "quadratic" (lightcap's model) or "blender_spot" (the cone as Blender renders it)
  int points = 0;
  double rms_relative = 0.0, max_abs_relative = 0.0;
  struct Point {
    Eigen::Vector2d xy_m;
    double rendered = 0.0, model = 0.0;
  };
  std::vector<Point> samples;
};

struct PathResult {
  std::optional<ImageDifference> floor_vs_truth, grey_vs_truth, chrome_vs_truth;
  PointCheck vs_model;               // the path's own model (ies: quadratic; gltf: blender_spot)
  std::optional<PointCheck> vs_quadratic;  // gltf: what the cone approximation costs against lightcap's model
  double floor_peak = 0.0;           // of the estimated floor (lux or relative)
};

struct RenderCheckSummary {
  std::string blender_version;
  bool usd_available = false;     // bpy.app.build_options.usd
  std::string usd_note;           // why the USD path is not rendered
  double ies_fac_per_candela = 0.0;
  double seconds = 0.0;           // Blender's run
  int renders = 0;
  bool photometric = false;
  bool has_truth = false;
  std::vector<ImportedLight> lights;
  std::map<std::string, PathResult> paths;
  report::FloorGrid floor;        // the floor view's pixels (row 0 at the smallest y, as the report's maps)
  std::filesystem::path out_dir;
};

// Where render_check.py is: beside this executable (the build copies it there), else the source tree's.
// InputError naming the places looked at when it is in none.
std::filesystem::path FindRenderCheckScript();

// The Blender executable of `blender` (PATH lookup); InputError "blender: not found ... (install: ...)".
std::filesystem::path FindBlender(const std::filesystem::path& blender);

// A prepared check: the inputs read, the truth lamps exported through the same writers (out/render_check/truth/),
// the reference set placed, job.json written. Run Blender with BlenderArgs (a child process: the CLI's), then
// AnalyseRenderCheck.
struct RenderCheckJob {
  std::filesystem::path session_dir, out_dir, job_file, log_file, result_file;
  RenderCheckOptions options;
  std::filesystem::path blender, script;
  report::FloorGrid floor;
  std::vector<report::SpotLight> estimated_model, truth_model;  // lightcap's illuminance model of each set
  struct ConeLight {                                            // the exported light as the glTF holds it
    std::string id;
    Eigen::Vector3d position_m, direction;
    double intensity, inner_rad, outer_rad;
  };
  std::vector<ConeLight> estimated_cones, truth_cones;
  bool photometric = false, has_truth = false, has_view = false;
};

// InputError for bad input: no lights.json / lights.gltf ("run lightcap export SESSION first"), no Blender, bad
// options.
RenderCheckJob PrepareRenderCheck(const std::filesystem::path& session_dir, const RenderCheckOptions& options);

// blender's arguments: -b --factory-startup --python <script> -- <job.json>.
std::vector<std::string> BlenderArgs(const RenderCheckJob& job);

// The one line Blender's run ended with: the script's "render_check.py: …" line from the log, else its last line.
std::string BlenderFailureLine(const std::filesystem::path& log_file);

// Reads result.json and the EXRs, compares, writes the outputs. InputError when Blender's result is missing or
// malformed (naming the file).
RenderCheckSummary AnalyseRenderCheck(const RenderCheckJob& job, double blender_seconds);

// Reads a linear EXR's first channel as CV_64F, row 0 = the image's top row. InputError naming the file.
cv::Mat ReadExr(const std::filesystem::path& path);

// The summary as render_check.json text and as the CLI's lines.
std::string RenderCheckJson(const RenderCheckSummary& s);
std::string RenderCheckLines(const RenderCheckSummary& s);

}  // namespace lightcap::render_check
