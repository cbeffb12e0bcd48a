// Calibration report: residual scatter plots and error histogram drawn with OpenCV, the YAML summary, all outputs.
#include "host/calib/calibration_report.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/base/error.h"
#include "common/io/calibration_file.h"
#include "common/io/text_file.h"

namespace lightcap::calib {
namespace {

constexpr int kPlotSize = 640;
constexpr int kMargin = 50;
constexpr int kMaxListedRejected = 1000;
const cv::Scalar kInk(40, 40, 40), kGrid(210, 210, 210), kInlier(180, 110, 40), kRejected(40, 40, 220);

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// A YAML double-quoted scalar.
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string List(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}

// A file-name-safe version of a camera id (ids are letters, digits, '_', '-', '.' already; anything else → '_').
std::string SafeName(const std::string& id) {
  std::string s = id;
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') c = '_';
  }
  return s;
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

cv::Scalar CameraColour(int c) {
  static const cv::Scalar kColours[] = {{180, 110, 40}, {40, 140, 230}, {60, 170, 60}, {40, 40, 200},
                                        {170, 90, 150}, {80, 80, 80},   {0, 180, 200}, {200, 160, 60}};
  return kColours[c % 8];
}

cv::Mat ResidualPlot(const CalibrationData& data, const CalibrationResult& result, int camera) {
  cv::Mat img(kPlotSize, kPlotSize, CV_8UC3, cv::Scalar(255, 255, 255));
  const BundleAdjustmentSummary& s = result.summary;
  const double rms = std::max(1e-6, s.camera_rms_px[camera]);
  std::vector<double> norms;
  int rejected = 0;
  for (const PointResidual& r : s.residuals) {
    if (r.camera != camera) continue;
    norms.push_back(r.residual_px.norm());
    if (!r.inlier) ++rejected;
  }
  std::sort(norms.begin(), norms.end());
  const double p99 = norms.empty() ? rms : norms[static_cast<std::size_t>(0.99 * (norms.size() - 1))];
  const double range = std::max(5.5 * rms, 1.1 * p99);  // pixels from the centre to the plot's edge
  const double centre = 0.5 * kPlotSize, half = 0.5 * kPlotSize - kMargin, scale = half / range;
  cv::line(img, {kMargin, static_cast<int>(centre)}, {kPlotSize - kMargin, static_cast<int>(centre)}, kGrid);
  cv::line(img, {static_cast<int>(centre), kMargin}, {static_cast<int>(centre), kPlotSize - kMargin}, kGrid);
  for (double k : {1.0, 3.0, 5.0}) {
    const int r = static_cast<int>(k * rms * scale);
    if (r < half) {
      cv::circle(img, {static_cast<int>(centre), static_cast<int>(centre)}, r, kGrid, 1, cv::LINE_AA);
      cv::putText(img, Fixed(k, 0) + "x RMS", {static_cast<int>(centre) + r + 2, static_cast<int>(centre) - 4},
                  cv::FONT_HERSHEY_SIMPLEX, 0.35, kInk, 1, cv::LINE_AA);
    }
  }
  for (const PointResidual& r : s.residuals) {
    if (r.camera != camera) continue;
    const double x = std::clamp(centre + r.residual_px.x() * scale, 2.0, kPlotSize - 3.0);
    const double y = std::clamp(centre + r.residual_px.y() * scale, 2.0, kPlotSize - 3.0);
    cv::circle(img, {static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))}, r.inlier ? 1 : 2,
               r.inlier ? kInlier : kRejected, cv::FILLED, cv::LINE_AA);
  }
  cv::rectangle(img, {kMargin, kMargin}, {kPlotSize - kMargin, kPlotSize - kMargin}, kInk);
  cv::putText(img, data.cameras[camera].id + ": reprojection errors (px), u right, v down", {kMargin, 30},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, kInk, 1, cv::LINE_AA);
  cv::putText(img,
              "RMS " + Fixed(s.camera_rms_px[camera], 3) + " px, " + std::to_string(s.camera_num_points[camera]) +
                  " points, " + std::to_string(rejected) + " rejected (red)",
              {kMargin, kPlotSize - 18}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kInk, 1, cv::LINE_AA);
  cv::putText(img, "-" + Fixed(range, 2), {kMargin - 5, static_cast<int>(centre) + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.35,
              kInk, 1, cv::LINE_AA);
  cv::putText(img, "+" + Fixed(range, 2), {kPlotSize - kMargin - 30, static_cast<int>(centre) + 15},
              cv::FONT_HERSHEY_SIMPLEX, 0.35, kInk, 1, cv::LINE_AA);
  return img;
}

cv::Mat ErrorHistogram(const CalibrationData& data, const CalibrationResult& result) {
  constexpr int kBins = 50;
  const BundleAdjustmentSummary& s = result.summary;
  std::vector<double> all;
  for (const PointResidual& r : s.residuals) {
    if (r.inlier) all.push_back(r.residual_px.norm());
  }
  std::sort(all.begin(), all.end());
  const double top =
      std::max({1e-6, 4.0 * s.rms_px, all.empty() ? 0.0 : all[static_cast<std::size_t>(0.995 * (all.size() - 1))]});
  std::vector<std::vector<int>> counts(data.NumCameras(), std::vector<int>(kBins, 0));
  int peak = 1;
  for (const PointResidual& r : s.residuals) {
    if (!r.inlier) continue;
    const int b = std::min(kBins - 1, static_cast<int>(r.residual_px.norm() / top * kBins));
    peak = std::max(peak, ++counts[r.camera][b]);
  }
  const int w = 800, h = 480, left = 60, right = 180, bottom = 50, upper = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double bx = double(w - left - right) / kBins, sy = double(h - upper - bottom) / peak;
  cv::rectangle(img, {left, upper}, {w - right, h - bottom}, kInk);
  for (int c = 0; c < data.NumCameras(); ++c) {
    std::vector<cv::Point> line;
    for (int b = 0; b < kBins; ++b) {
      const int y = h - bottom - static_cast<int>(counts[c][b] * sy);
      line.emplace_back(left + static_cast<int>(b * bx), y);
      line.emplace_back(left + static_cast<int>((b + 1) * bx), y);
    }
    cv::polylines(img, line, false, CameraColour(c), 1, cv::LINE_AA);
    cv::putText(img, data.cameras[c].id, {w - right + 10, upper + 15 + 16 * c}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                CameraColour(c), 1, cv::LINE_AA);
  }
  const int x_rms = left + static_cast<int>(s.rms_px / top * (w - left - right));
  cv::line(img, {x_rms, upper}, {x_rms, h - bottom}, kRejected, 1, cv::LINE_AA);
  cv::putText(img, "RMS " + Fixed(s.rms_px, 3) + " px", {x_rms + 4, upper + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              kRejected, 1, cv::LINE_AA);
  cv::putText(img, "reprojection error |e| (px), inliers of every camera", {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              kInk, 1, cv::LINE_AA);
  cv::putText(img, "0", {left - 4, h - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kInk, 1, cv::LINE_AA);
  cv::putText(img, Fixed(top, 2), {w - right - 20, h - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kInk, 1,
              cv::LINE_AA);
  cv::putText(img, std::to_string(peak), {10, upper + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kInk, 1, cv::LINE_AA);
  cv::putText(img, "points per bin", {10, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kInk, 1, cv::LINE_AA);
  return img;
}

}  // namespace

std::vector<std::string> WriteCalibrationReport(const CalibrationData& data, const CalibrationResult& result,
                                                const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(InputLocation{dir.string(), 0, ""}, "cannot create the report folder: " + ec.message());
  std::vector<std::string> files;
  for (int c = 0; c < data.NumCameras(); ++c) {
    const std::string name = "residuals_" + SafeName(data.cameras[c].id) + ".png";
    WritePng(ResidualPlot(data, result, c), dir / name);
    files.push_back(name);
  }
  WritePng(ErrorHistogram(data, result), dir / "error_histogram.png");
  files.push_back("error_histogram.png");
  return files;
}

std::string CalibrationSummaryYaml(const CalibrationData& data, const CalibrationResult& result) {
  const BundleAdjustmentSummary& s = result.summary;
  std::ostringstream y;
  y << "format: lightcap.calibration_summary/1\n";
  y << "success: " << (s.success ? "true" : "false") << "\n";
  y << "usable: " << (result.usable ? "true" : "false") << "\n";
  if (!result.usable) y << "problem: " << Quote(result.problem) << "\n";
  y << "message: " << Quote(s.message) << "\n";
  y << "rms_px: " << Num(s.rms_px) << "\n";
  y << "initial_cost: " << Num(s.initial_cost) << "  # ½Σ(e/σ)², whitened\n";
  y << "final_cost: " << Num(s.final_cost) << "\n";
  y << "num_residuals: " << s.num_residuals << "\n";
  y << "num_parameters: " << s.num_parameters << "\n";
  y << "degrees_of_freedom: " << s.degrees_of_freedom << "\n";
  // 2·cost ~ χ²(dof) when sigma_px is right; z is its standardised deviation.
  const double z =
      s.degrees_of_freedom > 0 ? (2 * s.final_cost - s.degrees_of_freedom) / std::sqrt(2.0 * s.degrees_of_freedom) : 0;
  y << "chi_square: {two_cost: " << Num(2 * s.final_cost) << ", dof: " << s.degrees_of_freedom << ", z: " << Fixed(z, 2)
    << "}\n";
  y << "variance_factor: " << Num(s.variance_factor) << "  # 2·cost/dof; the σ per coordinate is sigma_px·√factor\n";
  y << "iterations: " << s.iterations << "\n";
  y << "solves: " << s.num_solves << "\n";
  y << "covariance: " << (s.covariance_ok ? "true" : "false") << "\n";
  if (!s.covariance_message.empty()) y << "covariance_message: " << Quote(s.covariance_message) << "\n";
  y << "cameras:\n";
  for (int c = 0; c < data.NumCameras(); ++c) {
    const CameraToCalibrate& cam = data.cameras[c];
    int rejected = 0, failures = 0;
    for (const RejectedPoint& r : s.rejected) rejected += r.camera == c;
    for (const ProjectionFailure& f : s.projection_failures) failures += f.camera == c;
    y << "  - id: " << Quote(cam.id) << "\n";
    y << "    model: " << ModelName(cam.model) << "\n";
    y << "    image_size: [" << cam.width << ", " << cam.height << "]\n";
    y << "    params: " << List(result.estimate.intrinsics[c]) << "\n";
    if (s.covariance_ok && c < static_cast<int>(s.intrinsics_covariance.size())) {
      std::vector<double> sigma;
      for (int i = 0; i < s.intrinsics_covariance[c].rows(); ++i)
        sigma.push_back(std::sqrt(std::max(0.0, s.intrinsics_covariance[c](i, i))));
      y << "    params_sigma: " << List(sigma) << "\n";
      std::vector<double> ps;
      for (int i = 0; i < 6; ++i) ps.push_back(std::sqrt(std::max(0.0, s.pose_covariance[c](i, i))));
      y << "    pose_sigma: " << List(ps) << "  # ω [rad, camera frame], υ [m, world]\n";
    }
    const Rigid3d& T = result.estimate.T_world_cam[c];
    y << "    T_world_cam: {rotation_wxyz: " << List({T.rotation.w(), T.rotation.x(), T.rotation.y(), T.rotation.z()})
      << ", translation_m: " << List({T.translation.x(), T.translation.y(), T.translation.z()}) << "}\n";
    y << "    rms_px: " << Num(s.camera_rms_px[c]) << "\n";
    y << "    num_points: " << s.camera_num_points[c] << "\n";
    y << "    num_rejected: " << rejected << "\n";
    y << "    num_projection_failures: " << failures << "\n";
    if (c < static_cast<int>(result.init.size())) {
      const CameraInitInfo& i = result.init[c];
      y << "    init: {focal_source: " << i.focal_source << ", initial_focal_px: " << Num(i.initial_focal_px)
        << ", single_camera_rms_px: " << Num(i.single_camera_rms_px) << ", views: " << i.num_views << "}\n";
    }
  }
  y << "views:\n";
  for (int v = 0; v < data.NumViews(); ++v) {
    std::string cams;
    for (const PatternObservation& o : data.observations) {
      if (o.view == v) cams += (cams.empty() ? "" : ", ") + Quote(data.cameras[o.camera].id);
    }
    y << "  - {name: " << Quote(data.view_names[v]) << ", rms_px: " << Num(s.view_rms_px[v])
      << ", num_points: " << s.view_num_points[v] << ", cameras: [" << cams << "]";
    if (data.world_reference && data.world_reference->view == v) y << ", world_reference: true";
    y << "}\n";
  }
  y << "num_rejected: " << s.rejected.size() << "\n";
  y << "rejected:" << (s.rejected.empty() ? " []" : "") << "\n";
  for (std::size_t i = 0; i < s.rejected.size() && static_cast<int>(i) < kMaxListedRejected; ++i) {
    const RejectedPoint& r = s.rejected[i];
    y << "  - {camera: " << Quote(data.cameras[r.camera].id) << ", view: " << Quote(data.view_names[r.view])
      << ", point: " << r.point_id << ", error_px: " << Fixed(r.error_px, 3)
      << ", error_sigma: " << Fixed(r.error_sigma, 1) << "}\n";
  }
  y << "num_projection_failures: " << s.projection_failures.size() << "\n";
  y << "notes:" << (result.notes.empty() ? " []" : "") << "\n";
  for (const std::string& n : result.notes) y << "  - " << Quote(n) << "\n";
  return y.str();
}

std::vector<std::string> WriteCalibrationOutputs(const CalibrationData& data, const CalibrationResult& result,
                                                 const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(InputLocation{dir.string(), 0, ""}, "cannot create the output folder: " + ec.message());
  std::vector<std::string> files;
  WriteCalibrationFile(ToMultiCameraCalibration(data, result), dir / kCalibrationFile);
  files.push_back(kCalibrationFile);
  WriteTextFileAtomically(dir / kCalibrationSummaryFile, CalibrationSummaryYaml(data, result));
  files.push_back(kCalibrationSummaryFile);
  for (const std::string& f : WriteCalibrationReport(data, result, dir / kCalibrationReportDir)) {
    files.push_back(std::string(kCalibrationReportDir) + "/" + f);
  }
  return files;
}

}  // namespace lightcap::calib
