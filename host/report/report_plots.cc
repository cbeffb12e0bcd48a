// The report's plots (OpenCV drawing): plan views, fall-off curves, floor colour maps.
#include "host/report/report_plots.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "host/report/plot.h"

namespace lightcap::report {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kEllipsePx = 20.0;  // the largest σ ellipse's semi-major axis, about

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.42, cv::Scalar colour = Ink()) {
  cv::putText(img, s, at, kFont, scale, colour, 1, cv::LINE_AA);
}

int TextWidth(const std::string& s, double scale = 0.42) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, 1, &baseline).width;
}

// The plan's two world axes and their names.
Eigen::Vector2d Project(const Eigen::Vector3d& p, PlanView view) {
  return view == PlanView::kTop ? Eigen::Vector2d(p.x(), p.y()) : Eigen::Vector2d(p.x(), p.z());
}

// World (plan metres) → pixels: x right, the second axis up.
struct PlanFrame {
  Eigen::Vector2d lo, hi;
  double scale = 1.0;  // px per metre
  int left = 60, top = 40;
  cv::Point2d Px(const Eigen::Vector2d& w) const {
    return {left + (w.x() - lo.x()) * scale, top + (hi.y() - w.y()) * scale};
  }
  cv::Point Pi(const Eigen::Vector2d& w) const {
    const cv::Point2d p = Px(w);
    return {static_cast<int>(std::lround(std::clamp(p.x, -1e5, 1e5))),
            static_cast<int>(std::lround(std::clamp(p.y, -1e5, 1e5)))};
  }
};

// A unit vector orthogonal to `a`, and a second one completing a right-handed basis.
void Basis(const Eigen::Vector3d& a, Eigen::Vector3d* u, Eigen::Vector3d* v) {
  const Eigen::Vector3d helper = std::abs(a.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  *u = a.cross(helper).normalized();
  *v = a.cross(*u).normalized();
}

// Convex hull (pixels) of the apex and the rim of a cone of half-angle `half_angle` and slant length `length`.
std::vector<cv::Point> ConeHull(const PlanLight& l, double half_angle, double length, PlanView view,
                                const PlanFrame& f) {
  Eigen::Vector3d u, v;
  Basis(l.direction, &u, &v);
  const double a = std::clamp(half_angle, 0.0, 89.0 * kDeg);
  std::vector<cv::Point> pts{f.Pi(Project(l.position_m, view))};
  for (int k = 0; k < 72; ++k) {
    const double t = 2 * std::numbers::pi * k / 72;
    const Eigen::Vector3d g = std::cos(a) * l.direction + std::sin(a) * (std::cos(t) * u + std::sin(t) * v);
    pts.push_back(f.Pi(Project(l.position_m + length * g, view)));
  }
  std::vector<cv::Point> hull;
  cv::convexHull(pts, hull);
  return hull;
}

// 1-2-5 number ≤ x (x > 0).
double Nice(double x) {
  const double e = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * e <= x) return m * e;
  return e;
}

// The largest standard deviation of a light's position in the plan's two axes, metres.
double PlanSigma(const PlanLight& l, PlanView view, Eigen::Matrix2d* c2) {
  const int b = view == PlanView::kTop ? 1 : 2;
  const Eigen::Matrix3d& c = *l.covariance_m2;
  *c2 << c(0, 0), c(0, b), c(b, 0), c(b, b);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(*c2);
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

void DrawFrustum(cv::Mat& img, const ReportCamera& c, PlanView view, const PlanFrame& f) {
  const std::vector<double>& p = c.intrinsics.params;
  if (p.size() < 4 || !(p[0] > 0) || !(p[1] > 0)) return;
  const double w = c.intrinsics.width, h = c.intrinsics.height;
  const cv::Scalar colour(120, 120, 120);
  const Eigen::Vector3d centre = c.T_world_cam.translation;
  std::vector<cv::Point> corners;
  for (const Eigen::Vector2d& uv :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(w, h), Eigen::Vector2d(0, h)}) {
    const Eigen::Vector3d ray((uv.x() - p[2]) / p[0], (uv.y() - p[3]) / p[1], 1.0);
    corners.push_back(f.Pi(Project(centre + c.T_world_cam.rotation * (kFrustumDepthM * ray), view)));
  }
  const cv::Point o = f.Pi(Project(centre, view));
  for (const cv::Point& q : corners) cv::line(img, o, q, colour, 1, cv::LINE_AA);
  cv::polylines(img, corners, true, colour, 1, cv::LINE_AA);
  cv::circle(img, o, 2, colour, cv::FILLED, cv::LINE_AA);
  Text(img, c.id, o + cv::Point(4, 12), 0.35, colour);
}

}  // namespace

PlanScene MakePlanScene(const ReportInputs& in) {
  PlanScene s;
  for (const ReportLight& l : in.lights) {
    if (!l.Drawable()) continue;
    const double k1 = *l.record.k1, k2 = *l.record.k2;
    s.lights.push_back({l.record.id, *l.record.position_m, l.record.direction->normalized(), std::sqrt(-k2 / k1),
                        2.0 * std::sqrt(-k2 / (2.0 * k1)), l.position_covariance_m2});
  }
  s.probes = in.probes;
  s.cameras = in.cameras;
  return s;
}

cv::Mat DrawPlanView(const PlanScene& scene, PlanView view, double sigma_scale, double* sigma_scale_out, int width) {
  // Extent: everything drawn, the floor (z = 0) in the side view, 0.5 m around.
  std::vector<Eigen::Vector2d> pts;
  for (const PlanLight& l : scene.lights) pts.push_back(Project(l.position_m, view));
  for (const Eigen::Vector3d& p : scene.probes) pts.push_back(Project(p, view));
  for (const ReportCamera& c : scene.cameras) pts.push_back(Project(c.T_world_cam.translation, view));
  if (view == PlanView::kSide && !pts.empty()) pts.push_back({pts.front().x(), 0.0});
  PlanFrame f;
  f.lo = Eigen::Vector2d::Constant(-1.0);
  f.hi = Eigen::Vector2d::Constant(1.0);
  if (!pts.empty()) {
    f.lo = f.hi = pts.front();
    for (const Eigen::Vector2d& p : pts) {
      f.lo = f.lo.cwiseMin(p);
      f.hi = f.hi.cwiseMax(p);
    }
  }
  f.lo.array() -= 0.5;
  f.hi.array() += 0.5;
  if (view == PlanView::kSide) f.lo.y() = std::min(f.lo.y(), -0.2);
  const int right = 20, bottom = 70;
  f.scale = (width - f.left - right) / std::max(1.0, f.hi.x() - f.lo.x());
  const int height = f.top + bottom + static_cast<int>(std::ceil((f.hi.y() - f.lo.y()) * f.scale));
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Point plot_lo = f.Pi({f.lo.x(), f.hi.y()}), plot_hi = f.Pi({f.hi.x(), f.lo.y()});

  // Grid every 0.5 m, labels every metre.
  for (double x = std::ceil(f.lo.x() * 2) / 2; x <= f.hi.x(); x += 0.5) {
    const bool metre = std::abs(x - std::round(x)) < 1e-9;
    cv::line(img, f.Pi({x, f.lo.y()}), f.Pi({x, f.hi.y()}), metre ? GridColour() : cv::Scalar(235, 235, 235));
    if (metre) Text(img, Fmt("%.0f", x), f.Pi({x, f.lo.y()}) + cv::Point(-6, 16), 0.38);
  }
  for (double y = std::ceil(f.lo.y() * 2) / 2; y <= f.hi.y(); y += 0.5) {
    const bool metre = std::abs(y - std::round(y)) < 1e-9;
    cv::line(img, f.Pi({f.lo.x(), y}), f.Pi({f.hi.x(), y}), metre ? GridColour() : cv::Scalar(235, 235, 235));
    if (metre) Text(img, Fmt("%.0f", y), f.Pi({f.lo.x(), y}) + cv::Point(-26, 5), 0.38);
  }
  if (view == PlanView::kSide) cv::line(img, f.Pi({f.lo.x(), 0}), f.Pi({f.hi.x(), 0}), Ink(), 2);  // the floor
  cv::rectangle(img, plot_lo, plot_hi, Ink());

  for (const ReportCamera& c : scene.cameras) DrawFrustum(img, c, view, f);

  // Cones: filled to φ0, outlined at the beam half-angle, the axis.
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const PlanLight& l = scene.lights[i];
    const cv::Scalar colour = SeriesColour(static_cast<int>(i));
    cv::Mat overlay = img.clone();
    cv::fillConvexPoly(overlay, ConeHull(l, l.cutoff_rad, kConeLengthM, view, f), colour, cv::LINE_AA);
    cv::addWeighted(overlay, 0.18, img, 0.82, 0, img);
    const std::vector<std::vector<cv::Point>> outer{ConeHull(l, l.cutoff_rad, kConeLengthM, view, f)};
    const std::vector<std::vector<cv::Point>> beam{ConeHull(l, 0.5 * l.beam_angle_rad, kConeLengthM, view, f)};
    cv::polylines(img, outer, true, colour, 1, cv::LINE_AA);
    cv::polylines(img, beam, true, colour, 1, cv::LINE_AA);
    cv::line(img, f.Pi(Project(l.position_m, view)), f.Pi(Project(l.position_m + kConeLengthM * l.direction, view)),
             colour, 1, cv::LINE_AA);
  }

  for (const Eigen::Vector3d& p : scene.probes)
    cv::circle(img, f.Pi(Project(p, view)), 3, Ink(), cv::FILLED, cv::LINE_AA);

  // σ ellipses: one scale for all, so that the largest is visible.
  double max_sigma = 0.0;
  for (const PlanLight& l : scene.lights) {
    Eigen::Matrix2d c2;
    if (l.covariance_m2) max_sigma = std::max(max_sigma, PlanSigma(l, view, &c2));
  }
  double k = sigma_scale;
  if (!(k > 0)) k = max_sigma > 0 ? std::max(1.0, Nice(kEllipsePx / (max_sigma * f.scale))) : 1.0;
  if (sigma_scale_out) *sigma_scale_out = k;
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const PlanLight& l = scene.lights[i];
    const cv::Scalar colour = SeriesColour(static_cast<int>(i));
    const cv::Point at = f.Pi(Project(l.position_m, view));
    if (l.covariance_m2) {
      Eigen::Matrix2d c2;
      PlanSigma(l, view, &c2);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c2);
      const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt() * k * f.scale;
      const Eigen::Vector2d major = es.eigenvectors().col(1);
      const double angle = -std::atan2(major.y(), major.x()) / kDeg;  // image y is down
      if (ev.allFinite())
        cv::ellipse(img, at,
                    cv::Size(std::max(1, static_cast<int>(std::lround(std::min(ev(1), 400.0)))),
                             std::max(1, static_cast<int>(std::lround(std::min(ev(0), 400.0))))),
                    angle, 0, 360, Ink(), 1, cv::LINE_AA);
    }
    cv::circle(img, at, 3, colour, cv::FILLED, cv::LINE_AA);
    const std::string label = l.id + Fmt("  beam %.1f deg", l.beam_angle_rad / kDeg);
    const int label_x = at.x + 8 + TextWidth(label) < width - 4 ? at.x + 8 : at.x - 8 - TextWidth(label);
    Text(img, label, {label_x, at.y - 10}, 0.42, Ink());
  }

  // Title, scale bar, legend.
  Text(img,
       view == PlanView::kTop ? "Top view (looking down: x right, y up), metres"
                              : "Side view (from the front, looking along +y: x right, z up), metres",
       {f.left, 24}, 0.5);
  const cv::Point bar0(width - right - 10 - static_cast<int>(f.scale), 24);
  cv::line(img, bar0, bar0 + cv::Point(static_cast<int>(f.scale), 0), Ink(), 3);
  Text(img, "1 m", bar0 + cv::Point(-34, 5), 0.42);
  Text(img,
       "cones " + Fmt("%.1f", kConeLengthM) + " m long: filled to the cut-off phi0, outlined at the beam angle; " +
           "ellipses: position 1 sigma x" + Fmt("%.0f", k),
       {f.left, height - 26}, 0.38);
  Text(img, "black dots: probes; grey: cameras (frusta " + Fmt("%.1f", kFrustumDepthM) + " m deep)",
       {f.left, height - 10}, 0.38);
  return img;
}

cv::Mat DrawFalloffPlot(const ReportLight& light, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const double k1 = *light.record.k1, k2 = *light.record.k2;
  const double cutoff_deg = std::sqrt(-k2 / k1) / kDeg, half_beam_deg = std::sqrt(-k2 / (2 * k1)) / kDeg;
  double x_max = 1.1 * cutoff_deg, y_max = 1.15;
  for (const FalloffObservation& o : light.observations) {
    x_max = std::max(x_max, 1.05 * o.phi_deg);
    y_max = std::max(y_max, 1.05 * o.intensity / k2);
  }
  x_max = std::min(x_max, 180.0);
  y_max = std::min(y_max, 3.0);
  const int left = 56, right = 16, top = 36, bottom = 48;
  const double sx = (width - left - right) / x_max, sy = (height - top - bottom) / y_max;
  const auto px = [&](double x_deg, double y) {
    return cv::Point(static_cast<int>(std::lround(left + std::clamp(x_deg, 0.0, x_max) * sx)),
                     static_cast<int>(std::lround(height - bottom - std::clamp(y, 0.0, y_max) * sy)));
  };
  const double x_step = x_max > 60 ? 20 : 10;
  for (double x = 0; x <= x_max + 1e-9; x += x_step) {
    cv::line(img, px(x, 0), px(x, y_max), GridColour());
    Text(img, Fmt("%.0f", x), px(x, 0) + cv::Point(-8, 16), 0.38);
  }
  for (double y = 0; y <= y_max + 1e-9; y += 0.25) {
    cv::line(img, px(0, y), px(x_max, y), GridColour());
    Text(img, Fmt("%.2f", y), px(0, y) + cv::Point(-40, 4), 0.38);
  }
  cv::rectangle(img, px(0, y_max), px(x_max, 0), Ink());
  // 50 % level and the beam half-angle.
  cv::line(img, px(0, 0.5), px(half_beam_deg, 0.5), cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
  cv::line(img, px(half_beam_deg, 0), px(half_beam_deg, 0.5), cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
  // The fitted curve, 0 beyond φ0.
  std::vector<cv::Point> curve;
  for (int i = 0; i <= 400; ++i) {
    const double phi_deg = x_max * i / 400;
    const double phi = phi_deg * kDeg;
    curve.push_back(px(phi_deg, phi_deg < cutoff_deg ? (k1 * phi * phi + k2) / k2 : 0.0));
  }
  cv::polylines(img, curve, false, SeriesColour(1), 2, cv::LINE_AA);
  int saturated = 0;
  for (const FalloffObservation& o : light.observations) {
    const cv::Point p = px(o.phi_deg, o.intensity / k2);
    if (o.saturated) {
      ++saturated;
      cv::drawMarker(img, p, RejectedColour(), cv::MARKER_TILTED_CROSS, 8, 1, cv::LINE_AA);
    } else {
      cv::circle(img, p, 3, InlierColour(), cv::FILLED, cv::LINE_AA);
    }
  }
  std::string title = light.record.id + ": I/k2, k2 = " + Fmt("%.4g", k2) + ", phi0 = " + Fmt("%.2f", cutoff_deg) +
                      " deg, beam " + Fmt("%.2f", 2 * half_beam_deg) + " deg";
  if (light.rms_residual) title += ", fit RMS " + Fmt("%.2f", 100 * *light.rms_residual) + " %";
  Text(img, title, {left, 22}, 0.4);
  Text(img,
       "phi off the beam axis (deg); " + std::to_string(light.observations.size() - saturated) +
           " measurements (dots), " + std::to_string(saturated) + " saturated (red x, not fitted)",
       {left, height - 12}, 0.38);
  return img;
}

cv::Mat DrawFloorMap(const cv::Mat& values, const FloorGrid& grid, const MapStyle& style, int map_width) {
  const int ppc_w = map_width;  // the map's width in pixels
  const int map_height = std::max(1, static_cast<int>(std::lround(static_cast<double>(map_width) * grid.ny / grid.nx)));
  const int left = 50, top = 36, bottom = 40, bar_gap = 24, bar_w = 18, bar_labels = 70;
  const int width = left + ppc_w + bar_gap + bar_w + bar_labels, height = top + map_height + bottom;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const double span = style.vmax > style.vmin ? style.vmax - style.vmin : 1.0;
  // Colours of [0, 1]: a lookup table of 256 entries.
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::Mat lut(1, 256, CV_8UC3);
  if (style.diverging) {
    for (int i = 0; i < 256; ++i) {
      const double t = i / 255.0 * 2 - 1;  // −1 blue … 0 white … +1 red
      const double a = std::abs(t);
      const cv::Vec3d white(255, 255, 255), blue(180, 90, 30), red(30, 40, 200);
      const cv::Vec3d c = t < 0 ? (1 - a) * white + a * blue : (1 - a) * white + a * red;
      lut.at<cv::Vec3b>(0, i) = cv::Vec3b(static_cast<uchar>(c[0]), static_cast<uchar>(c[1]), static_cast<uchar>(c[2]));
    }
  } else {
    cv::applyColorMap(ramp, lut, cv::COLORMAP_INFERNO);
  }
  cv::Mat cells(grid.ny, grid.nx, CV_8UC3);
  for (int iy = 0; iy < grid.ny; ++iy)
    for (int ix = 0; ix < grid.nx; ++ix) {
      const int row = grid.ny - 1 - iy;  // y up
      const double v = values.at<double>(iy, ix);
      if ((style.mask && style.mask->at<uchar>(iy, ix) == 0) || !std::isfinite(v)) {
        cells.at<cv::Vec3b>(row, ix) = cv::Vec3b(200, 200, 200);
        continue;
      }
      const int i = static_cast<int>(std::lround(std::clamp((v - style.vmin) / span, 0.0, 1.0) * 255));
      cells.at<cv::Vec3b>(row, ix) = lut.at<cv::Vec3b>(0, i);
    }
  cv::Mat scaled;
  cv::resize(cells, scaled, cv::Size(ppc_w, map_height), 0, 0, cv::INTER_NEAREST);
  scaled.copyTo(img(cv::Rect(left, top, ppc_w, map_height)));
  const double s = ppc_w / grid.Width();  // px per metre
  const auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(left + (x - grid.x0_m) * s)),
                     static_cast<int>(std::lround(top + map_height - (y - grid.y0_m) * s)));
  };
  for (double x = std::ceil(grid.x0_m); x <= grid.x0_m + grid.Width() + 1e-9; x += 1) {
    cv::line(img, px(x, grid.y0_m), px(x, grid.y0_m) + cv::Point(0, 5), Ink());
    Text(img, Fmt("%.0f", x), px(x, grid.y0_m) + cv::Point(-6, 18), 0.38);
  }
  for (double y = std::ceil(grid.y0_m); y <= grid.y0_m + grid.Height() + 1e-9; y += 1) {
    cv::line(img, px(grid.x0_m, y), px(grid.x0_m, y) - cv::Point(5, 0), Ink());
    Text(img, Fmt("%.0f", y), px(grid.x0_m, y) + cv::Point(-26, 4), 0.38);
  }
  cv::rectangle(img, cv::Rect(left, top, ppc_w, map_height), Ink());
  for (const auto& [xy, id] : style.markers) {
    const cv::Point p = px(xy.x(), xy.y());
    cv::drawMarker(img, p, cv::Scalar(255, 255, 255), cv::MARKER_CROSS, 12, 2, cv::LINE_AA);
    cv::drawMarker(img, p, Ink(), cv::MARKER_CROSS, 10, 1, cv::LINE_AA);
    cv::putText(img, id, p + cv::Point(7, -5), kFont, 0.42, Ink(), 3, cv::LINE_AA);
    Text(img, id, p + cv::Point(7, -5), 0.42, cv::Scalar(255, 255, 255));
  }
  // Colour bar: vmax on top, 5 ticks, the units.
  const int bx = left + ppc_w + bar_gap;
  for (int r = 0; r < map_height; ++r) {
    const int i = static_cast<int>(std::lround(255.0 * (map_height - 1 - r) / std::max(1, map_height - 1)));
    cv::line(img, {bx, top + r}, {bx + bar_w, top + r}, cv::Scalar(lut.at<cv::Vec3b>(0, i)));
  }
  cv::rectangle(img, cv::Rect(bx, top, bar_w, map_height), Ink());
  for (int t = 0; t <= 4; ++t) {
    const double v = style.vmin + span * t / 4;
    const int y = top + map_height - 1 - static_cast<int>(std::lround((map_height - 1) * t / 4.0));
    cv::line(img, {bx + bar_w, y}, {bx + bar_w + 4, y}, Ink());
    Text(img, Fmt("%.3g", std::abs(v) < 1e-12 * span ? 0.0 : v), {bx + bar_w + 6, y + 4}, 0.36);
  }
  Text(img, style.units, {bx - 4, top - 8}, 0.4);
  Text(img, style.title, {left, 22}, 0.45);
  Text(img, std::string("x (m) right, y (m) up") + (style.mask ? "; grey: not compared (too dark)" : ""),
       {left, height - 8}, 0.36);
  return img;
}

std::vector<unsigned char> EncodePng(const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", image, bytes)) throw std::runtime_error("cannot encode a plot as PNG");
  return bytes;
}

}  // namespace lightcap::report
