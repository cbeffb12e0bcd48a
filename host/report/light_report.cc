// The HTML page of lightcap report (docs/report.md).
#include "host/report/light_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "host/lights/light_compare.h"
#include "host/report/plot.h"
#include "host/report/report_plots.h"

namespace lightcap::report {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr const char* kDash = "&ndash;";

std::string Fmt(const char* format, double v) {
  if (!std::isfinite(v)) return kDash;
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}
std::string Fmt(const char* format, const std::optional<double>& v) { return v ? Fmt(format, *v) : kDash; }
// f(v) formatted when `has`, else a dash.
std::string FmtIf(bool has, const char* format, double v) { return has ? Fmt(format, v) : kDash; }

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Base64(const std::vector<unsigned char>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned n =
        (bytes[i] << 16) | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) | (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

std::string Vec(const std::optional<Eigen::Vector3d>& v, const char* format) {
  if (!v || !v->allFinite()) return kDash;
  return "(" + Fmt(format, v->x()) + ", " + Fmt(format, v->y()) + ", " + Fmt(format, v->z()) + ")";
}

constexpr const char* kStyle = R"(body{font-family:sans-serif;margin:2em auto;max-width:1200px;color:#282828;
line-height:1.4}h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right;
font-variant-numeric:tabular-nums}th{background:#f2f2f2}td.l,th.l{text-align:left}figure{display:inline-block;
margin:.5em 1em .5em 0;vertical-align:top}figcaption{font-size:.9em;color:#555;max-width:900px}
img{border:1px solid #ddd}.note{color:#555}.bad{color:#b00})";

class Page {
 public:
  explicit Page(LightReport* r) : r_(r) {}
  void Add(const std::string& s) { html_ += s; }
  void Plot(const std::string& id, const cv::Mat& image, const std::string& caption) {
    ReportPlot p{id, caption, EncodePng(image)};
    html_ += "<figure><img id=\"" + id + "\" alt=\"" + Escape(caption) + "\" width=\"" + std::to_string(image.cols) +
             "\" height=\"" + std::to_string(image.rows) + "\" src=\"data:image/png;base64," + Base64(p.png) +
             "\"><figcaption>" + Escape(caption) + "</figcaption></figure>\n";
    r_->plots.push_back(std::move(p));
  }
  void PlotFile(const std::string& id, const std::vector<unsigned char>& png, const std::string& caption) {
    html_ += "<figure><img id=\"" + id + "\" alt=\"" + Escape(caption) + "\" src=\"data:image/png;base64," +
             Base64(png) + "\"><figcaption>" + Escape(caption) + "</figcaption></figure>\n";
    r_->plots.push_back({id, caption, png});
  }
  std::string Take() { return std::move(html_); }

 private:
  LightReport* r_;
  std::string html_;
};

std::vector<unsigned char> ReadBytes(const std::filesystem::path& path) {
  std::vector<unsigned char> bytes;
  if (FILE* f = std::fopen(path.c_str(), "rb")) {
    unsigned char buf[65536];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), f)) > 0;) bytes.insert(bytes.end(), buf, buf + n);
    std::fclose(f);
  }
  return bytes;
}

bool IsPng(const std::vector<unsigned char>& b) {
  return b.size() > 8 && b[0] == 0x89 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G';
}

void CalibrationSection(const ReportInputs& in, Page* page) {
  page->Add("<h2 id=\"calibration\">Calibration residuals</h2>\n");
  if (!in.has_calibration) {
    page->Add("<p class=\"note\">No out/calibration.yaml (run lightcap calibrate SESSION): no camera residuals.</p>\n");
    return;
  }
  page->Add(
      "<table><tr><th class=\"l\">camera</th><th class=\"l\">role</th><th>image (px)</th><th>fx (px)</th>"
      "<th>RMS reprojection error (px)</th><th>points</th><th class=\"l\">position (m)</th></tr>\n");
  for (const ReportCamera& c : in.cameras)
    page->Add("<tr><td class=\"l\">" + Escape(c.id) + "</td><td class=\"l\">" + Escape(c.role) + "</td><td>" +
              std::to_string(c.intrinsics.width) + " &times; " + std::to_string(c.intrinsics.height) + "</td><td>" +
              (c.intrinsics.params.empty() ? kDash : Fmt("%.1f", c.intrinsics.params[0])) + "</td><td>" +
              Fmt("%.3f", c.rms_px) + "</td><td>" +
              (c.num_observations ? std::to_string(*c.num_observations) : std::string(kDash)) +
              "</td><td class=\"l\">" + Vec(c.T_world_cam.translation, "%.3f") + "</td></tr>\n");
  page->Add("</table>\n");
  for (const std::filesystem::path& png : in.calibration_pngs) {
    const std::vector<unsigned char> bytes = ReadBytes(png);
    if (!IsPng(bytes)) continue;
    page->PlotFile("plot-calibration-" + SafeFileName(png.stem().string()), bytes,
                   "out/calibration_report/" + png.filename().string() +
                       " (lightcap calibrate: residuals in pixels, circles at 1, 3, 5 x RMS)");
  }
}

void LightsTable(const ReportInputs& in, Page* page) {
  const bool cd = in.candela_per_unit.has_value();
  page->Add(
      "<table><tr><th class=\"l\">light</th><th class=\"l\">status</th><th class=\"l\">position (m)</th>"
      "<th>&sigma; (mm)</th><th class=\"l\">direction</th><th>&sigma; (deg)</th><th>k2</th><th>&sigma; (%)</th>"
      "<th>beam angle (deg)</th><th>&sigma; (deg)</th><th>cut-off &phi;0 (deg)</th><th>intensity (cd)</th>"
      "<th>probes</th></tr>\n");
  for (const ReportLight& l : in.lights) {
    const lights::LightRecord& r = l.record;
    const bool has_k2_sigma = r.k2 && r.k2_sigma && *r.k2 > 0;
    const std::string pos_sigma_mm =
        FmtIf(r.position_sigma_m.has_value(), "%.2f", r.position_sigma_m ? r.position_sigma_m->norm() * 1e3 : 0.0);
    const std::string k2_sigma_pct = FmtIf(has_k2_sigma, "%.2f", has_k2_sigma ? 100 * *r.k2_sigma / *r.k2 : 0.0);
    page->Add("<tr><td class=\"l\">" + Escape(r.id) + "</td><td class=\"l" + (r.status == "ok" ? "" : " bad") + "\">" +
              Escape(r.status) + "</td><td class=\"l\">" + Vec(r.position_m, "%.4f") + "</td><td>" + pos_sigma_mm +
              "</td><td class=\"l\">" + Vec(r.direction, "%.4f") + "</td><td>" + Fmt("%.3f", r.direction_sigma_deg) +
              "</td><td>" + Fmt("%.5g", r.k2) + "</td><td>" + k2_sigma_pct + "</td><td>" +
              Fmt("%.2f", r.beam_angle_deg) + "</td><td>" + Fmt("%.3f", r.beam_angle_sigma_deg) + "</td><td>" +
              Fmt("%.2f", r.cutoff_half_angle_deg) + "</td><td>" +
              (cd ? Fmt("%.1f", r.intensity_cd) : std::string(kDash)) + "</td><td>" + std::to_string(r.num_probes) +
              "</td></tr>\n");
  }
  page->Add(
      "</table>\n<p class=\"note\">&sigma; of the position: &radic;(trace) of its covariance; of the direction: "
      "&radic;(trace) of its tangent covariance. k2 is the peak intensity in lights.json's units" +
      std::string(cd ? " (intensity = k2 &times; the photometric scale, " + Escape(in.photometric_note) + ")"
                     : " (relative: no photometric reference, lightcap estimate --lux)") +
      ".</p>\n");
}

void ComparisonTable(const ReportInputs& in, Page* page) {
  std::vector<lights::LightRecord> records;
  for (const ReportLight& l : in.lights) records.push_back(l.record);
  const lights::LightComparison c = lights::CompareLights(records, *in.truth);
  page->Add(
      "<h3>Against the truth (the paper's table)</h3>\n<table><tr><th class=\"l\">lamp</th>"
      "<th class=\"l\">light</th><th>probes</th><th>position error (mm)</th><th>&sigma; (mm)</th>"
      "<th>direction error (deg)</th><th>&sigma; (deg)</th><th>k2 error (%)</th><th>&sigma; (%)</th>"
      "<th>beam angle: estimated / true (deg)</th><th>error (deg)</th></tr>\n");
  int found = 0;
  for (const lights::LampComparison& lc : c.lamps) {
    if (!lc.light) {
      page->Add("<tr><td class=\"l\">" + Escape(lc.lamp->id) + "</td><td class=\"l bad\" colspan=\"10\">" +
                (lc.seen_by >= 2 ? "missed (seen by " + std::to_string(lc.seen_by) + " probes)"
                                 : "not triangulable (seen by " + std::to_string(lc.seen_by) + " probe(s))") +
                "</td></tr>\n");
      continue;
    }
    ++found;
    const lights::LightRecord& l = *lc.light;
    const std::string k2_err =
        FmtIf(lc.k2_relative_error.has_value(), "%+.3f", lc.k2_relative_error ? 100 * *lc.k2_relative_error : 0.0);
    const std::string k2_sigma =
        FmtIf(l.k2_sigma.has_value(), "%.3f", l.k2_sigma ? 100 * *l.k2_sigma / lc.lamp->k2 : 0.0);
    page->Add(
        "<tr><td class=\"l\">" + Escape(lc.lamp->id) + "</td><td class=\"l\">" + Escape(l.id) + "</td><td>" +
        std::to_string(l.num_probes) + "</td><td>" + Fmt("%.2f", lc.position_error_m * 1e3) + "</td><td>" +
        FmtIf(l.position_sigma_m.has_value(), "%.2f", l.position_sigma_m ? l.position_sigma_m->norm() * 1e3 : 0.0) +
        "</td><td>" + Fmt("%.3f", lc.direction_error_deg) + "</td><td>" + Fmt("%.3f", l.direction_sigma_deg) +
        "</td><td>" + k2_err + "</td><td>" + k2_sigma + "</td><td>" + Fmt("%.3f", l.beam_angle_deg) + " / " +
        Fmt("%.3f", lc.lamp->BeamAngleRad() / kDeg) + "</td><td>" + Fmt("%+.3f", lc.beam_angle_error_deg) +
        "</td></tr>\n");
  }
  for (const lights::LightRecord* f : c.false_lights)
    page->Add("<tr><td class=\"l bad\">false</td><td class=\"l\">" + Escape(f->id) +
              "</td><td colspan=\"9\" class=\"l\">no lamp within 0.5 m</td></tr>\n");
  page->Add("</table>\n<p>Found " + std::to_string(found) + " of " + std::to_string(c.lamps.size()) + " lamps, " +
            std::to_string(c.missed) + " missed, " + std::to_string(c.false_lights.size()) +
            " false lights (lightcap compare prints the same table).</p>\n");
}

void IlluminanceSection(const ReportInputs& in, LightReport* r, Page* page) {
  page->Add("<h2 id=\"illuminance\">Floor illuminance</h2>\n");
  Eigen::Vector2d lo, hi;
  FloorArea(in, &lo, &hi);
  r->grid = MakeFloorGrid(lo, hi, kFloorCellM);
  const std::vector<SpotLight> est = in.EstimatedSpots();
  const cv::Mat est_map = FloorIlluminance(est, r->grid);
  double peak_est = 0.0, peak_true = 0.0;
  cv::minMaxLoc(est_map, nullptr, &peak_est);
  r->peak_illuminance = peak_est;
  const std::string units = r->photometric ? "lux" : "relative";
  MapStyle style;
  style.units = units;
  for (const SpotLight& l : est) style.markers.push_back({l.position_m.head<2>(), l.id});
  cv::Mat true_map;
  if (in.truth) {
    true_map = FloorIlluminance(in.TrueSpots(), r->grid);
    cv::minMaxLoc(true_map, nullptr, &peak_true);
  }
  style.vmax = std::max({peak_est, peak_true, 1e-12});
  page->Add("<p>E = &Sigma; I(&phi;)&middot;cos(incidence)/d&sup2; on the floor (z = 0), " +
            Fmt("%.0f", r->grid.cell_m * 100) + " cm cells over x " + Fmt("%.2f", r->grid.x0_m) + " to " +
            Fmt("%.2f", r->grid.x0_m + r->grid.Width()) + " m, y " + Fmt("%.2f", r->grid.y0_m) + " to " +
            Fmt("%.2f", r->grid.y0_m + r->grid.Height()) + " m (the probes' and cameras' extent and 0.5 m), from the " +
            std::to_string(est.size()) + " drawable lights; " +
            (r->photometric ? "in lux (" + Escape(in.photometric_note) + ")"
                            : std::string("relative units (lights.json's k2 per m&sup2;: no photometric reference)")) +
            ". Peak " + Fmt("%.4g", peak_est) + " " + units +
            ". No shadows or bounce light: the lamps' direct "
            "light only.</p>\n");
  style.title = "Floor illuminance from the estimated lights (" + units + ")";
  page->Plot("plot-illuminance", DrawFloorMap(est_map, r->grid, style), style.title);
  if (!in.truth) return;
  MapStyle truth_style = style;
  truth_style.title = "Floor illuminance from the true lamps (" + units + ")";
  truth_style.markers.clear();
  for (const SpotLight& l : in.TrueSpots()) truth_style.markers.push_back({l.position_m.head<2>(), l.id});
  page->Plot("plot-illuminance-truth", DrawFloorMap(true_map, r->grid, truth_style), truth_style.title);
  r->vs_truth = CompareMaps(est_map, true_map);
  const MapDifference& d = *r->vs_truth;
  cv::Mat percent = d.relative * 100.0;
  MapStyle diff_style;
  diff_style.title = "Difference (estimated - true)/true, % (lit floor: true >= 5 % of its peak)";
  diff_style.units = "%";
  diff_style.diverging = true;
  const double range = std::max(0.1, std::ceil(100 * d.max_abs_relative * 10) / 10);
  diff_style.vmin = -range;
  diff_style.vmax = range;
  diff_style.mask = &d.lit;
  diff_style.markers = style.markers;
  page->Plot("plot-illuminance-difference", DrawFloorMap(percent, r->grid, diff_style), diff_style.title);
  page->Add("<p id=\"illuminance-summary\"><b>Estimated vs true illuminance:</b> RMS " +
            Fmt("%.3f", 100 * d.rms_relative) + " %, max " + Fmt("%.3f", 100 * d.max_abs_relative) + " % over the " +
            std::to_string(d.cells) + " lit cells (true &ge; 5 % of its peak " + Fmt("%.4g", d.peak_true) + " " +
            units + "); largest difference anywhere " + Fmt("%.3f", 100 * d.max_abs_of_peak) + " % of the peak.</p>\n");
}


// The Blender render check's figures and images when `lightcap render-check` has run (docs/report.md "Render
// check"): out/render_check/render_check.json and its PNGs.
void RenderCheckSectionOf(const nlohmann::json& j, const std::filesystem::path& dir, Page* page);

void RenderCheckSection(const ReportInputs& in, Page* page) {
  const std::filesystem::path dir = in.session_dir / "out" / "render_check";
  page->Add("<h2 id=\"render-check\">Render check in Blender</h2>\n");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadBytes(dir / "render_check.json"));
  } catch (const nlohmann::json::exception&) {
    page->Add("<p class=\"note\">No out/render_check/render_check.json: run lightcap render-check SESSION (Blender "
              "3.4) to render these lights in Cycles, then this report again.</p>\n");
    return;
  }
  try {
    RenderCheckSectionOf(j, dir, page);
  } catch (const nlohmann::json::exception& e) {  // a malformed file: said, not an internal error
    page->Add("<p class=\"note\">" + Escape((dir / "render_check.json").string() + ": " + e.what()) + "</p>\n");
  }
}

void RenderCheckSectionOf(const nlohmann::json& j, const std::filesystem::path& dir, Page* page) {
  const auto num = [](const nlohmann::json& v, const char* key, double scale, const char* format) {
    return v.is_object() && v.contains(key) && v[key].is_number() ? Fmt(format, scale * v[key].get<double>())
                                                                   : std::string(kDash);
  };
  double pos = 0, dir_err = 0, cone = 0;
  int found = 0;
  for (const auto& l : j.value("lights", nlohmann::json::array())) {
    found += l.value("found", false);
    pos = std::max(pos, l.value("position_error_m", 0.0));
    dir_err = std::max(dir_err, l.value("direction_error_deg", 0.0));
    cone = std::max({cone, l.value("outer_cone_error_deg", 0.0), l.value("inner_cone_error_deg", 0.0)});
  }
  page->Add("<p>Blender " + Escape(j.value("blender_version", std::string("?"))) + " imported " +
            std::to_string(found) + " of " + std::to_string(j.value("lights", nlohmann::json::array()).size()) +
            " exported lights (lights.gltf, its own glTF importer): positions within " + Fmt("%.3g", pos * 1e3) +
            " mm, beam axes within " + Fmt("%.3g", dir_err) + "&deg;, cones within " + Fmt("%.3g", cone) +
            "&deg;. Cycles rendered a diffuse floor (direct light), a grey and a chrome ball, one light at a time "
            "(noise-free at 1 sample). Paths: <b>gltf</b> the imported spot lights; <b>ies</b> the same lights shaped "
            "by the IES files. " + Escape(j.value("usd_note", std::string())) + ".</p>\n");
  page->Add("<table><tr><th class=\"l\">path</th><th>floor vs lightcap's model: points</th><th>RMS %</th>"
            "<th>max %</th><th class=\"l\">model</th><th>floor vs truth RMS %</th><th>max %</th>"
            "<th>grey ball vs truth RMS %</th><th>chrome ball RMS %</th></tr>\n");
  const nlohmann::json paths = j.value("paths", nlohmann::json::object());  // named: items() must not dangle
  const auto at = [](const nlohmann::json& o, const char* key) {
    return o.is_object() && o.contains(key) ? o.at(key) : nlohmann::json();
  };
  for (const auto& [name, p] : paths.items()) {
    const nlohmann::json m = at(p, "floor_vs_model");
    page->Add("<tr><td class=\"l\">" + Escape(name) + "</td><td>" + std::to_string(m.is_object() ? m.value("points", 0) : 0) + "</td><td>" +
              num(m, "rms_relative", 100, "%.3f") + "</td><td>" + num(m, "max_abs_relative", 100, "%.3f") +
              "</td><td class=\"l\">" + Escape(m.is_object() ? m.value("model", std::string()) : std::string()) +
              "</td><td>" + num(at(p, "floor_vs_truth"), "rms_relative", 100, "%.3f") + "</td><td>" +
              num(at(p, "floor_vs_truth"), "max_abs_relative", 100, "%.3f") + "</td><td>" +
              num(at(p, "grey_ball_vs_truth"), "rms_relative", 100, "%.3f") + "</td><td>" +
              num(at(p, "chrome_ball_vs_truth"), "rms_relative", 100, "%.3f") + "</td></tr>\n");
  }
  page->Add("</table>\n");
  for (const char* f : {"estimated_gltf_principal", "truth_gltf_principal", "difference_gltf_principal",
                        "estimated_gltf_floor", "difference_gltf_floor", "difference_ies_floor"}) {
    const std::vector<unsigned char> png = ReadBytes(dir / (std::string(f) + ".png"));
    if (!IsPng(png)) continue;
    const std::string name(f);
    const std::string caption =
        name.rfind("difference", 0) == 0
            ? "Blender: (estimated - truth)/truth, " + name.substr(11) + " (blue -5 %, white 0, red +5 %; grey: unlit)"
            : "Blender (Cycles): " + name;
    page->PlotFile("plot-render-check-" + name, png, caption);
  }
}

}  // namespace

LightReport BuildLightReport(const ReportInputs& in) {
  LightReport r;
  r.photometric = in.candela_per_unit.has_value();
  r.title = "lightcap report: " + in.session_name;
  for (const ReportLight& l : in.lights) (l.Drawable() ? r.lights_drawn : r.lights_not_drawn)++;
  Page page(&r);
  page.Add("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + Escape(r.title) +
           "</title><style>" + kStyle + "</style></head><body>\n<h1>" + Escape(r.title) + "</h1>\n");
  page.Add("<p>Session <code>" + Escape(in.session_dir.string()) + "</code>, lights from <code>" +
           Escape(in.lights_file.string()) + "</code>: " + std::to_string(in.lights.size()) + " lights (" +
           std::to_string(r.lights_not_drawn) + " not ok), " + std::to_string(in.probes.size()) + " probes" +
           (in.probes_source.empty() ? "" : " (" + Escape(in.probes_source) + ")") + ", " +
           std::to_string(in.cameras.size()) + " calibrated cameras; intensities " +
           (r.photometric ? "in candela" : "relative") + (in.truth ? "; a simulated session (truth/truth.yaml)" : "") +
           ". docs/report.md describes every part of this page.</p>\n");
  // The lights first (table, plan views, fall-off fits, the estimate's warnings), then how well the floor and a
  // renderer agree, then the calibration underneath (docs/report.md).
  page.Add("<h2 id=\"lights\">Lights</h2>\n");
  LightsTable(in, &page);
  if (in.truth) ComparisonTable(in, &page);
  if (r.lights_not_drawn > 0) {
    page.Add("<p class=\"bad\">Listed but not drawn (status not ok):</p><ul>\n");
    for (const ReportLight& l : in.lights) {
      if (l.Drawable()) continue;
      std::string why;
      for (const std::string& p : l.problems) why += (why.empty() ? "" : "; ") + p;
      page.Add("<li>" + Escape(l.record.id) + " (" + Escape(l.record.status) + ")" +
               (why.empty() ? "" : ": " + Escape(why)) + "</li>\n");
    }
    page.Add("</ul>\n");
  }

  page.Add("<h2 id=\"plan\">Probes, lights and cameras</h2>\n");
  const PlanScene scene = MakePlanScene(in);
  double k_top = 0.0, k_side = 0.0;
  const cv::Mat top = DrawPlanView(scene, PlanView::kTop, 0.0, &k_top);
  const cv::Mat side = DrawPlanView(scene, PlanView::kSide, 0.0, &k_side);
  page.Plot("plot-top-view", top,
            "Top view: each light at its position with its cone to the cut-off phi0 (filled) and to its beam angle "
            "(outline), its 1 sigma position ellipse magnified x" +
                Fmt("%.0f", k_top) + "; probes as dots, cameras as frusta.");
  page.Plot("plot-side-view", side,
            "Side view (from the front, x right, z up): the same, ellipses magnified x" + Fmt("%.0f", k_side) + ".");

  page.Add(
      "<h2 id=\"falloff\">Fall-off fits</h2>\n<p>Each light's measurements (the probes' blobs: intensity "
      "y = B&middot;d&sup2;/C(&theta;) against the angle &phi; off the fitted beam axis), normalised by k2, and "
      "the fitted I(&phi;)/k2 = (k1&middot;&phi;&sup2; + k2)/k2 up to the cut-off &phi;0; the grey lines mark "
      "50 % of the peak at half the beam angle. Saturated blobs (red crosses) are left out of the fit.</p>\n");
  for (const ReportLight& l : in.lights)
    if (l.Drawable())
      page.Plot("plot-falloff-" + SafeFileName(l.record.id), DrawFalloffPlot(l),
                "Fall-off of " + l.record.id + ": " + std::to_string(l.observations.size()) + " measurements");

  if (!in.warnings.empty()) {
    page.Add("<h2 id=\"warnings\">Warnings of lightcap estimate</h2><ul>\n");
    for (const std::string& w : in.warnings) page.Add("<li>" + Escape(w) + "</li>\n");
    page.Add("</ul>\n");
  }
  IlluminanceSection(in, &r, &page);
  RenderCheckSection(in, &page);
  CalibrationSection(in, &page);
  page.Add("</body></html>\n");
  r.html = page.Take();
  return r;
}

std::string ReportSummaryLine(const LightReport& r) {
  std::string s = std::to_string(r.plots.size()) + " plots, " + std::to_string(r.lights_drawn) + " lights drawn (" +
                  std::to_string(r.lights_not_drawn) + " not ok, listed), floor peak " +
                  Fmt("%.4g", r.peak_illuminance) + (r.photometric ? " lux" : " (relative)");
  if (r.vs_truth)
    s += "; estimated vs true illuminance: RMS " + Fmt("%.3f", 100 * r.vs_truth->rms_relative) + " %, max " +
         Fmt("%.3f", 100 * r.vs_truth->max_abs_relative) + " % over the lit floor";
  return s;
}

}  // namespace lightcap::report
