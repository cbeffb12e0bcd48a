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
#include "host/report/plot.h"

namespace lightcap::calib {
namespace {

constexpr int kPlotSize = 640;
constexpr int kMaxListedRejected = 1000;
using report::Fixed;
using report::Num;
using report::WritePng;

cv::Mat ResidualPlot(const CalibrationData& data, const CalibrationResult& result, int camera) {
  const BundleAdjustmentSummary& s = result.summary;
  std::vector<report::ResidualPoint> points;
  int rejected = 0;
  for (const PointResidual& r : s.residuals) {
    if (r.camera != camera) continue;
    points.push_back({r.residual_px, r.inlier});
    if (!r.inlier) ++rejected;
  }
  return report::ResidualScatter(
      points, s.camera_rms_px[camera], data.cameras[camera].id + ": reprojection errors (px), u right, v down",
      "RMS " + Fixed(s.camera_rms_px[camera], 3) + " px, " + std::to_string(s.camera_num_points[camera]) + " points, " +
          std::to_string(rejected) + " rejected (red)",
      kPlotSize);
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
  cv::rectangle(img, {left, upper}, {w - right, h - bottom}, report::Ink());
  for (int c = 0; c < data.NumCameras(); ++c) {
    std::vector<cv::Point> line;
    for (int b = 0; b < kBins; ++b) {
      const int y = h - bottom - static_cast<int>(counts[c][b] * sy);
      line.emplace_back(left + static_cast<int>(b * bx), y);
      line.emplace_back(left + static_cast<int>((b + 1) * bx), y);
    }
    cv::polylines(img, line, false, report::SeriesColour(c), 1, cv::LINE_AA);
    cv::putText(img, data.cameras[c].id, {w - right + 10, upper + 15 + 16 * c}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                report::SeriesColour(c), 1, cv::LINE_AA);
  }
  const int x_rms = left + static_cast<int>(s.rms_px / top * (w - left - right));
  cv::line(img, {x_rms, upper}, {x_rms, h - bottom}, report::RejectedColour(), 1, cv::LINE_AA);
  cv::putText(img, "RMS " + Fixed(s.rms_px, 3) + " px", {x_rms + 4, upper + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              report::RejectedColour(), 1, cv::LINE_AA);
  cv::putText(img, "reprojection error |e| (px), inliers of every camera", {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              report::Ink(), 1, cv::LINE_AA);
  cv::putText(img, "0", {left - 4, h - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, report::Ink(), 1, cv::LINE_AA);
  cv::putText(img, Fixed(top, 2), {w - right - 20, h - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, report::Ink(), 1,
              cv::LINE_AA);
  cv::putText(img, std::to_string(peak), {10, upper + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.4, report::Ink(), 1, cv::LINE_AA);
  cv::putText(img, "points per bin", {10, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.4, report::Ink(), 1, cv::LINE_AA);
  return img;
}

std::string IntList(const std::vector<int>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

}  // namespace

std::vector<std::string> WriteCalibrationReport(const CalibrationData& data, const CalibrationResult& result,
                                                const std::filesystem::path& dir) {
  report::CreateReportDir(dir);
  std::vector<std::string> files;
  for (int c = 0; c < data.NumCameras(); ++c) {
    const std::string name = "residuals_" + report::SafeFileName(data.cameras[c].id) + ".png";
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
  if (!result.usable) y << "problem: " << report::YamlQuote(result.problem) << "\n";
  y << "message: " << report::YamlQuote(s.message) << "\n";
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
  if (!s.covariance_message.empty()) y << "covariance_message: " << report::YamlQuote(s.covariance_message) << "\n";
  y << "cameras:\n";
  for (int c = 0; c < data.NumCameras(); ++c) {
    const CameraToCalibrate& cam = data.cameras[c];
    int rejected = 0, failures = 0;
    for (const RejectedPoint& r : s.rejected) rejected += r.camera == c;
    for (const ProjectionFailure& f : s.projection_failures) failures += f.camera == c;
    y << "  - id: " << report::YamlQuote(cam.id) << "\n";
    y << "    model: " << ModelName(cam.model) << "\n";
    y << "    image_size: [" << cam.width << ", " << cam.height << "]\n";
    y << "    params: " << report::YamlList(result.estimate.intrinsics[c]) << "\n";
    if (s.covariance_ok && c < static_cast<int>(s.intrinsics_covariance.size())) {
      std::vector<double> sigma;
      for (int i = 0; i < s.intrinsics_covariance[c].rows(); ++i)
        sigma.push_back(std::sqrt(std::max(0.0, s.intrinsics_covariance[c](i, i))));
      y << "    params_sigma: " << report::YamlList(sigma) << "\n";
      std::vector<double> ps;
      for (int i = 0; i < 6; ++i) ps.push_back(std::sqrt(std::max(0.0, s.pose_covariance[c](i, i))));
      y << "    pose_sigma: " << report::YamlList(ps) << "  # ω [rad, camera frame], υ [m, world]\n";
    }
    const Rigid3d& T = result.estimate.T_world_cam[c];
    y << "    T_world_cam: {rotation_wxyz: "
      << report::YamlList({T.rotation.w(), T.rotation.x(), T.rotation.y(), T.rotation.z()})
      << ", translation_m: " << report::YamlList({T.translation.x(), T.translation.y(), T.translation.z()}) << "}\n";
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
      if (o.view == v) cams += (cams.empty() ? "" : ", ") + report::YamlQuote(data.cameras[o.camera].id);
    }
    y << "  - {name: " << report::YamlQuote(data.view_names[v]) << ", rms_px: " << Num(s.view_rms_px[v])
      << ", num_points: " << s.view_num_points[v] << ", cameras: [" << cams << "]";
    if (data.world_reference && data.world_reference->view == v) y << ", world_reference: true";
    y << "}\n";
  }
  if (!data.coverage.empty()) {
    // Which camera took part in which view (session input): the views a late or restarted unit missed.
    y << "coverage:\n";
    for (const ViewCoverage& c : data.coverage) {
      y << "  - {camera: " << report::YamlQuote(c.camera_id) << ", seen: " << c.seen.size()
        << ", not_seen: " << c.not_seen.size() << ", no_frame: " << c.no_frame.size()
        << ", views_without_a_frame: " << IntList(c.no_frame) << "}\n";
    }
  }
  y << "left_out:" << (data.left_out.empty() ? " []" : "") << "\n";
  for (const LeftOutCamera& l : data.left_out)
    y << "  - {camera: " << report::YamlQuote(l.camera_id) << ", why: " << report::YamlQuote(l.why) << "}\n";
  y << "num_rejected: " << s.rejected.size() << "\n";
  y << "rejected:" << (s.rejected.empty() ? " []" : "") << "\n";
  for (std::size_t i = 0; i < s.rejected.size() && static_cast<int>(i) < kMaxListedRejected; ++i) {
    const RejectedPoint& r = s.rejected[i];
    y << "  - {camera: " << report::YamlQuote(data.cameras[r.camera].id)
      << ", view: " << report::YamlQuote(data.view_names[r.view]) << ", point: " << r.point_id
      << ", error_px: " << Fixed(r.error_px, 3) << ", error_sigma: " << Fixed(r.error_sigma, 1) << "}\n";
  }
  y << "num_projection_failures: " << s.projection_failures.size() << "\n";
  y << "notes:" << (result.notes.empty() ? " []" : "") << "\n";
  for (const std::string& n : result.notes) y << "  - " << report::YamlQuote(n) << "\n";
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
