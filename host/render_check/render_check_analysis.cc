// lightcap render-check: Blender's renders against the truth's and lightcap's models (host/render_check/render_check.h).
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "host/render_check/blender_lights.h"
#include "host/render_check/render_check.h"
#include "host/report/plot.h"
#include "host/report/report_plots.h"

namespace lightcap::render_check {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kLitFraction = 0.05;    // compared where the reference is ≥ 5 % of its peak (the report's rule)
constexpr double kPointFraction = 0.10;  // the point checks: the model ≥ 10 % of its peak
constexpr int kPointsPerSide = 16;       // a 16 × n grid of candidate floor points

Eigen::Vector3d Vec3(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) / kDeg;
}

// E at a floor point of the cone lights as Cycles renders them (BlenderSpotAttenuation).
double BlenderSpotIlluminance(const std::vector<RenderCheckJob::ConeLight>& lights, const Eigen::Vector3d& p) {
  double e = 0.0;
  for (const auto& l : lights) {
    const Eigen::Vector3d to_light = l.position_m - p;
    const double d = to_light.norm(), cos_incidence = to_light.z();
    if (!(d > 0) || !(cos_incidence > 0)) continue;
    const double phi = std::atan2(l.direction.cross(-to_light).norm(), l.direction.dot(-to_light));
    e += l.intensity * BlenderSpotAttenuation(phi, BlenderSpotFromGltf(l.inner_rad, l.outer_rad)) * cos_incidence /
         (d * d * d);
  }
  return e;
}

// The summed image of one set/path/view (CV_64F radiance), or empty when Blender rendered none.
cv::Mat Sum(const json& set, const std::string& path, const std::string& view) {
  cv::Mat sum;
  for (const json& r : set.at("renders")) {
    if (r.at("path") != path || r.at("view") != view) continue;
    const cv::Mat m = ReadExr(r.at("file").get<std::string>());
    if (sum.empty()) sum = cv::Mat::zeros(m.size(), CV_64F);
    if (m.size() != sum.size()) throw InputError(r.at("file").get<std::string>() + ": image size differs");
    sum += m;
  }
  return sum;
}

ImageDifference Difference(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, cv::Mat* relative) {
  double peak = 0.0;
  cv::minMaxLoc(b, nullptr, &peak, nullptr, nullptr, mask);
  ImageDifference d;
  *relative = cv::Mat::zeros(b.size(), CV_64F);
  double sum = 0.0, sum2 = 0.0;
  for (int r = 0; r < b.rows; ++r)
    for (int c = 0; c < b.cols; ++c) {
      const double t = b.at<double>(r, c);
      if ((!mask.empty() && !mask.at<uchar>(r, c)) || !(t >= kLitFraction * peak) || !(peak > 0)) continue;
      const double rel = (a.at<double>(r, c) - t) / t;
      relative->at<double>(r, c) = rel;
      sum += rel;
      sum2 += rel * rel;
      d.max_abs_relative = std::max(d.max_abs_relative, std::abs(rel));
      ++d.pixels;
    }
  if (d.pixels > 0) {
    d.rms_relative = std::sqrt(sum2 / d.pixels);
    d.mean_relative = sum / d.pixels;
  }
  return d;
}

// The disc inside a ball's silhouette (90 % of its radius: the limb's pixels are half floor).
cv::Mat BallMask(const json& view, const std::string& id, cv::Size size) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  for (const json& b : view.at("balls"))
    if (b.at("id") == id)
      cv::circle(mask, cv::Point2d(b.at("centre_px").at(0).get<double>() - 0.5, b.at("centre_px").at(1).get<double>() - 0.5),
                 static_cast<int>(0.9 * b.at("radius_px").get<double>()), cv::Scalar(255), cv::FILLED);
  return mask;
}

// The floor render as illuminance in the report's FloorGrid layout (row 0 at the smallest y).
cv::Mat FloorIlluminanceOf(const cv::Mat& radiance, double albedo) {
  cv::Mat e;
  cv::flip(radiance, e, 0);
  return e * IlluminanceFromRadiance(1.0, albedo);
}

template <typename Model>
PointCheck CheckPoints(const cv::Mat& rendered, const report::FloorGrid& g, const std::string& name, Model model) {
  PointCheck pc;
  pc.model = name;
  const int stride = std::max(1, g.nx / kPointsPerSide);
  double peak = 0.0;
  for (int iy = stride / 2; iy < g.ny; iy += stride)
    for (int ix = stride / 2; ix < g.nx; ix += stride) peak = std::max(peak, model(g.CellCentre(ix, iy)));
  double sum2 = 0.0;
  for (int iy = stride / 2; iy < g.ny; iy += stride)
    for (int ix = stride / 2; ix < g.nx; ix += stride) {
      const Eigen::Vector3d p = g.CellCentre(ix, iy);
      const double m = model(p);
      if (!(m >= kPointFraction * peak) || !(peak > 0)) continue;
      const double e = rendered.at<double>(iy, ix), rel = (e - m) / m;
      pc.samples.push_back({p.head<2>(), e, m});
      sum2 += rel * rel;
      pc.max_abs_relative = std::max(pc.max_abs_relative, std::abs(rel));
    }
  pc.points = static_cast<int>(pc.samples.size());
  pc.rms_relative = pc.points ? std::sqrt(sum2 / pc.points) : 0.0;
  return pc;
}

// A linear render shown with a fixed exposure (the reference's peak at white) and an sRGB-like gamma.
cv::Mat Preview(const cv::Mat& radiance, double peak) {
  cv::Mat v = radiance / std::max(peak, 1e-30);
  cv::min(v, 1.0, v);
  cv::max(v, 0.0, v);
  cv::pow(v, 1.0 / 2.2, v);
  cv::Mat out;
  v.convertTo(out, CV_8U, 255.0);
  cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  return out;
}

// (a − b)/b on a blue–white–red scale of ±range, grey where not compared.
cv::Mat DifferenceImage(const cv::Mat& relative, const cv::Mat& b, double range) {
  double peak = 0.0;
  cv::minMaxLoc(b, nullptr, &peak);
  cv::Mat out(relative.size(), CV_8UC3);
  for (int r = 0; r < relative.rows; ++r)
    for (int c = 0; c < relative.cols; ++c) {
      if (!(b.at<double>(r, c) >= kLitFraction * peak)) {
        out.at<cv::Vec3b>(r, c) = {160, 160, 160};
        continue;
      }
      const double t = std::clamp(relative.at<double>(r, c) / range, -1.0, 1.0);
      const uchar fade = static_cast<uchar>(255 * (1 - std::abs(t)));
      out.at<cv::Vec3b>(r, c) = t >= 0 ? cv::Vec3b(fade, fade, 255) : cv::Vec3b(255, fade, fade);
    }
  return out;
}

json DifferenceJson(const std::optional<ImageDifference>& d) {
  if (!d) return nullptr;
  return {{"pixels", d->pixels}, {"rms_relative", d->rms_relative}, {"max_abs_relative", d->max_abs_relative},
          {"mean_relative", d->mean_relative}};
}

json PointsJson(const PointCheck& p) {
  json samples = json::array();
  for (const auto& s : p.samples) samples.push_back({{"xy_m", {s.xy_m.x(), s.xy_m.y()}}, {"rendered", s.rendered}, {"model", s.model}});
  return {{"model", p.model}, {"points", p.points}, {"rms_relative", p.rms_relative},
          {"max_abs_relative", p.max_abs_relative}, {"samples", samples}};
}

std::vector<ImportedLight> CompareImports(const RenderCheckJob& job, const json& set) {
  std::vector<ImportedLight> out;
  for (const auto& l : job.estimated_cones) {
    ImportedLight il;
    il.id = l.id;
    il.expected_energy_w = BlenderWattsFromCandela(l.intensity);
    for (const json& r : set.at("lights")) {
      if (r.at("name") != l.id) continue;
      il.found = true;
      il.position_error_m = (Vec3(r.at("position_m")) - l.position_m).norm();
      il.direction_error_deg = AngleDeg(Vec3(r.at("direction")), l.direction);
      il.energy_w = r.at("energy_w").get<double>();
      il.imported_radius_m = r.at("imported_radius_m").get<double>();
      if (r.contains("outer_cone_deg")) {
        il.outer_cone_error_deg = std::abs(r.at("outer_cone_deg").get<double>() - l.outer_rad / kDeg);
        il.inner_cone_error_deg = std::abs(r.at("inner_cone_deg").get<double>() - l.inner_rad / kDeg);
      } else {
        il.outer_cone_error_deg = il.inner_cone_error_deg = 180.0;  // not a spot light
      }
    }
    out.push_back(il);
  }
  return out;
}

void AnalysePath(const RenderCheckJob& job, const json& est_set, const json* truth_set, const json& result,
                 const std::string& path, RenderCheckSummary* s) {
  PathResult pr;
  const double albedo = job.options.floor_albedo;
  const cv::Mat est_floor = FloorIlluminanceOf(Sum(est_set, path, "floor"), albedo);
  if (est_floor.rows != job.floor.ny || est_floor.cols != job.floor.nx)
    throw InputError(job.result_file.string() + ": the floor render's size differs from the job's");
  cv::minMaxLoc(est_floor, nullptr, &pr.floor_peak);
  const fs::path& o = job.out_dir;
  report::WritePng(Preview(est_floor, pr.floor_peak), o / ("estimated_" + path + "_floor.png"));
  if (path == "ies") {
    pr.vs_model = CheckPoints(est_floor, job.floor, "quadratic",
                              [&](const Eigen::Vector3d& p) { return report::Illuminance(job.estimated_model, p); });
  } else {
    pr.vs_model = CheckPoints(est_floor, job.floor, "blender_spot",
                              [&](const Eigen::Vector3d& p) { return BlenderSpotIlluminance(job.estimated_cones, p); });
    pr.vs_quadratic = CheckPoints(est_floor, job.floor, "quadratic", [&](const Eigen::Vector3d& p) {
      return report::Illuminance(job.estimated_model, p);
    });
  }
  if (truth_set) {
    const cv::Mat truth_floor = FloorIlluminanceOf(Sum(*truth_set, path, "floor"), albedo);
    cv::Mat rel;
    pr.floor_vs_truth = Difference(est_floor, truth_floor, cv::Mat(), &rel);
    report::WritePng(Preview(truth_floor, pr.floor_peak), o / ("truth_" + path + "_floor.png"));
    cv::Mat shown;
    cv::flip(DifferenceImage(rel, truth_floor, 0.05), shown, 0);  // north up, as the renders
    report::WritePng(shown, o / ("difference_" + path + "_floor.png"));
    if (job.has_view && est_set.contains("view")) {
      const std::string cam = est_set.at("view").at("camera");
      const cv::Mat a = Sum(est_set, path, cam), b = Sum(*truth_set, path, cam);
      double peak = 0.0;
      cv::minMaxLoc(b, nullptr, &peak);
      report::WritePng(Preview(a, peak), o / ("estimated_" + path + "_" + cam + ".png"));
      report::WritePng(Preview(b, peak), o / ("truth_" + path + "_" + cam + ".png"));
      cv::Mat grey_rel, chrome_rel;
      const cv::Mat grey = BallMask(est_set.at("view"), "grey", b.size());
      const cv::Mat chrome = BallMask(est_set.at("view"), "chrome", b.size());
      pr.grey_vs_truth = Difference(a, b, grey, &grey_rel);
      pr.chrome_vs_truth = Difference(a, b, chrome, &chrome_rel);
      cv::Mat all_rel;
      Difference(a, b, cv::Mat(), &all_rel);
      report::WritePng(DifferenceImage(all_rel, b, 0.05), o / ("difference_" + path + "_" + cam + ".png"));
    }
  }
  (void)result;
  s->paths[path] = pr;
}

}  // namespace

cv::Mat ReadExr(const fs::path& path) {
  ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);  // OpenCV 4.6 reads EXR only when asked to
  const cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(path.string() + ": cannot read the EXR (OpenCV with OpenEXR)");
  std::vector<cv::Mat> channels;
  cv::split(m, channels);
  cv::Mat out;
  channels.back().convertTo(out, CV_64F);  // BGR order: the last is R (white lights: R = G = B)
  return out;
}

RenderCheckSummary AnalyseRenderCheck(const RenderCheckJob& job, double blender_seconds) {
  json result;
  try {
    result = json::parse(ReadTextFile(job.result_file));
  } catch (const json::exception& e) {
    throw InputError(job.result_file.string() + ": " + e.what());
  }
  RenderCheckSummary s;
  s.out_dir = job.out_dir;
  s.floor = job.floor;
  s.seconds = blender_seconds;
  s.photometric = job.photometric;
  s.has_truth = job.has_truth;
  try {
    s.blender_version = result.at("blender_version");
    s.usd_available = result.at("usd_available");
    s.ies_fac_per_candela = result.value("ies_fac_per_candela", 0.0);
    const json* est = nullptr;
    const json* truth = nullptr;
    for (const json& set : result.at("sets")) {
      s.renders += static_cast<int>(set.at("renders").size());
      if (set.at("id") == "estimated") est = &set;
      if (set.at("id") == "truth") truth = &set;
    }
    if (!est) throw InputError(job.result_file.string() + ": no estimated set");
    s.lights = CompareImports(job, *est);
    for (const std::string& path : job.options.paths) AnalysePath(job, *est, truth, result, path, &s);
  } catch (const json::exception& e) {
    throw InputError(job.result_file.string() + ": " + e.what());
  }
  s.usd_note = s.usd_available
                   ? "this Blender has USD; lightcap's check renders glTF and IES"
                   : "Blender " + s.blender_version + " is built without USD (bpy.app.build_options.usd = False): "
                     "no USD importer (bpy.ops.wm.usd_import is not registered), lights.usda is not rendered";
  WriteTextFileAtomically(job.out_dir / kRenderCheckFile, RenderCheckJson(s));
  return s;
}

std::string RenderCheckJson(const RenderCheckSummary& s) {
  json lights = json::array();
  for (const ImportedLight& l : s.lights)
    lights.push_back({{"id", l.id}, {"found", l.found}, {"position_error_m", l.position_error_m},
                      {"direction_error_deg", l.direction_error_deg}, {"outer_cone_error_deg", l.outer_cone_error_deg},
                      {"inner_cone_error_deg", l.inner_cone_error_deg}, {"energy_w", l.energy_w},
                      {"expected_energy_w", l.expected_energy_w}, {"imported_radius_m", l.imported_radius_m}});
  json paths = json::object();
  for (const auto& [name, p] : s.paths)
    paths[name] = {{"floor_peak", p.floor_peak},
                   {"floor_vs_truth", DifferenceJson(p.floor_vs_truth)},
                   {"grey_ball_vs_truth", DifferenceJson(p.grey_vs_truth)},
                   {"chrome_ball_vs_truth", DifferenceJson(p.chrome_vs_truth)},
                   {"floor_vs_model", PointsJson(p.vs_model)},
                   {"floor_vs_quadratic", p.vs_quadratic ? PointsJson(*p.vs_quadratic) : json(nullptr)}};
  const json j = {{"format", kRenderCheckFormat},
                  {"blender_version", s.blender_version},
                  {"usd_available", s.usd_available},
                  {"usd_note", s.usd_note},
                  {"ies_fac_per_candela", s.ies_fac_per_candela},
                  {"blender_seconds", s.seconds},
                  {"renders", s.renders},
                  {"units", s.photometric ? "lux" : "relative"},
                  {"has_truth", s.has_truth},
                  {"floor", {{"x0_m", s.floor.x0_m}, {"y0_m", s.floor.y0_m}, {"cell_m", s.floor.cell_m},
                             {"nx", s.floor.nx}, {"ny", s.floor.ny}}},
                  {"lights", lights},
                  {"paths", paths}};
  return j.dump(1) + "\n";
}

std::string RenderCheckLines(const RenderCheckSummary& s) {
  char buf[512];
  std::string out;
  double pos = 0, dir = 0, cone = 0;
  int found = 0;
  for (const ImportedLight& l : s.lights) {
    found += l.found;
    pos = std::max(pos, l.position_error_m);
    dir = std::max(dir, l.direction_error_deg);
    cone = std::max({cone, l.outer_cone_error_deg, l.inner_cone_error_deg});
  }
  std::snprintf(buf, sizeof buf,
                "Blender %s: %d renders in %.1f s; glTF import: %d of %zu lights, position within %.3g mm, "
                "direction %.3g deg, cone %.3g deg\n",
                s.blender_version.c_str(), s.renders, s.seconds, found, s.lights.size(), 1e3 * pos, dir, cone);
  out += buf;
  for (const auto& [name, p] : s.paths) {
    std::snprintf(buf, sizeof buf, "%s: floor at %d points vs lightcap's %s model: RMS %.2f %%, max %.2f %%", name.c_str(),
                  p.vs_model.points, p.vs_model.model.c_str(), 100 * p.vs_model.rms_relative,
                  100 * p.vs_model.max_abs_relative);
    out += buf;
    if (p.vs_quadratic) {
      std::snprintf(buf, sizeof buf, " (vs the quadratic fall-off: RMS %.2f %%, max %.2f %%)",
                    100 * p.vs_quadratic->rms_relative, 100 * p.vs_quadratic->max_abs_relative);
      out += buf;
    }
    if (p.floor_vs_truth) {
      std::snprintf(buf, sizeof buf, "; estimated vs truth: floor RMS %.2f %% over %d px", 100 * p.floor_vs_truth->rms_relative,
                    p.floor_vs_truth->pixels);
      out += buf;
    }
    if (p.grey_vs_truth) {
      std::snprintf(buf, sizeof buf, ", grey ball RMS %.2f %%, chrome ball RMS %.2f %%", 100 * p.grey_vs_truth->rms_relative,
                    100 * p.chrome_vs_truth->rms_relative);
      out += buf;
    }
    out += "\n";
  }
  out += "usd: " + s.usd_note + "\n";
  return out;
}

}  // namespace lightcap::render_check
