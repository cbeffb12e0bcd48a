// Shared report helpers: formatting, PNG output, the residual scatter plot.
#include "host/report/plot.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "common/base/error.h"

namespace lightcap::report {

cv::Scalar Ink() { return {40, 40, 40}; }
cv::Scalar GridColour() { return {210, 210, 210}; }
cv::Scalar InlierColour() { return {180, 110, 40}; }
cv::Scalar RejectedColour() { return {40, 40, 220}; }

cv::Scalar SeriesColour(int index) {
  static const cv::Scalar kColours[] = {{180, 110, 40}, {40, 140, 230}, {60, 170, 60}, {40, 40, 200},
                                        {170, 90, 150}, {80, 80, 80},   {0, 180, 200}, {200, 160, 60}};
  return kColours[((index % 8) + 8) % 8];
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string YamlQuote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string YamlList(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}

std::string SafeFileName(const std::string& id) {
  std::string s = id;
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') c = '_';
  }
  return s;
}

void CreateReportDir(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(InputLocation{dir.string(), 0, ""}, "cannot create the report folder: " + ec.message());
}

void WritePng(const cv::Mat& image, const std::filesystem::path& path) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image);
  } catch (const cv::Exception& e) {
    throw InputError(InputLocation{path.string(), 0, ""}, std::string("cannot write the plot: ") + e.what());
  }
  if (!ok) throw InputError(InputLocation{path.string(), 0, ""}, "cannot write the plot");
}

cv::Mat ResidualScatter(const std::vector<ResidualPoint>& points, double rms_px, const std::string& title,
                        const std::string& footer, int size) {
  const int margin = std::max(20, size * 5 / 64);
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  const double rms = std::max(1e-6, std::isfinite(rms_px) ? rms_px : 0.0);
  std::vector<double> norms;
  for (const ResidualPoint& p : points) norms.push_back(p.residual_px.norm());
  std::sort(norms.begin(), norms.end());
  const double p99 = norms.empty() ? rms : norms[static_cast<std::size_t>(0.99 * (norms.size() - 1))];
  const double range = std::max(5.5 * rms, 1.1 * p99);  // pixels from the centre to the plot's edge
  const double centre = 0.5 * size, half = 0.5 * size - margin, scale = half / range;
  const int c = static_cast<int>(centre);
  cv::line(img, {margin, c}, {size - margin, c}, GridColour());
  cv::line(img, {c, margin}, {c, size - margin}, GridColour());
  for (double k : {1.0, 3.0, 5.0}) {
    const int r = static_cast<int>(k * rms * scale);
    if (r < half) {
      cv::circle(img, {c, c}, r, GridColour(), 1, cv::LINE_AA);
      cv::putText(img, Fixed(k, 0) + "x RMS", {c + r + 2, c - 4}, cv::FONT_HERSHEY_SIMPLEX, 0.35, Ink(), 1,
                  cv::LINE_AA);
    }
  }
  for (const ResidualPoint& p : points) {
    if (!p.residual_px.allFinite()) continue;
    const double x = std::clamp(centre + p.residual_px.x() * scale, 2.0, size - 3.0);
    const double y = std::clamp(centre + p.residual_px.y() * scale, 2.0, size - 3.0);
    cv::circle(img, {static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))}, p.inlier ? 1 : 2,
               p.inlier ? InlierColour() : RejectedColour(), cv::FILLED, cv::LINE_AA);
  }
  cv::rectangle(img, {margin, margin}, {size - margin, size - margin}, Ink());
  cv::putText(img, title, {margin, margin - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, Ink(), 1, cv::LINE_AA);
  cv::putText(img, footer, {margin, size - 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, Ink(), 1, cv::LINE_AA);
  cv::putText(img, "-" + Fixed(range, 2), {margin - 5, c + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.35, Ink(), 1, cv::LINE_AA);
  cv::putText(img, "+" + Fixed(range, 2), {size - margin - 30, c + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.35, Ink(), 1,
              cv::LINE_AA);
  return img;
}

}  // namespace lightcap::report
