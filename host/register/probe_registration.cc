// Probe registration of a session: every capture, probe_poses.yaml, the report PNGs.
#include "host/register/probe_registration.h"

#include <opencv2/imgproc.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "common/io/yaml_reader.h"
#include "common/studio/studio_yaml_nodes.h"
#include "host/report/plot.h"

namespace lightcap::reg {
namespace {

using report::Fixed;
using report::Num;
using report::YamlList;
using report::YamlQuote;

constexpr double kRadToDeg = 180.0 / M_PI;

std::string PoseYaml(const Rigid3d& T) {
  const Eigen::Quaterniond q = T.rotation.w() < 0 ? Eigen::Quaterniond(-T.rotation.coeffs()) : T.rotation;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "{rotation_wxyz: [%.17g, %.17g, %.17g, %.17g], translation_m: [%.17g, %.17g, %.17g]}",
                q.w(), q.x(), q.y(), q.z(), T.translation.x(), T.translation.y(), T.translation.z());
  return buf;
}

std::string Vec3Yaml(const Eigen::Vector3d& v) { return YamlList({v.x(), v.y(), v.z()}); }

// Never a NaN in a file: a non-finite value (which the estimator does not produce) is written as 0.
double Clean(double v) { return std::isfinite(v) ? v : 0.0; }

}  // namespace

RigCamPrior ResolveRigCam(const session::SessionPaths& paths, const Studio& studio,
                          const std::optional<std::filesystem::path>& hand_eye) {
  if (hand_eye) return ReadHandEyeFile(*hand_eye);
  std::error_code ec;
  const std::filesystem::path session_file = paths.OutDir() / kHandEyeFile;
  if (std::filesystem::exists(session_file, ec)) return ReadHandEyeFile(session_file);
  if (!studio.rig || !studio.rig->T_rig_cam) {
    throw InputError("rig.T_rig_cam is not calibrated: run lightcap handeye " + paths.root().string() + " first");
  }
  RigCamPrior prior;
  prior.source = "studio";
  prior.T_rig_cam = *studio.rig->T_rig_cam;
  if (studio.rig->T_rig_cam_sigma) {
    const double r = studio.rig->T_rig_cam_sigma->rotation_rad, t = studio.rig->T_rig_cam_sigma->translation_m;
    prior.covariance.diagonal() << r * r, r * r, r * r, t * t, t * t, t * t;
  }
  return prior;
}

std::vector<WitnessCamera> LoadSessionWitnesses(const session::SessionPaths& paths, const Studio& studio,
                                                const std::optional<std::filesystem::path>& calibration,
                                                std::filesystem::path* used) {
  const std::filesystem::path file = calibration ? *calibration : paths.OutDir() / "calibration.yaml";
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    throw InputError(file.string() + ": no calibration (run lightcap calibrate " + paths.root().string() +
                     " first, or pass --calibration FILE)");
  }
  if (used) *used = file;
  return LoadWitnessCameras(file, studio);
}

ProbeRegistration RegisterProbes(const Rig& rig, const std::vector<WitnessCamera>& cams, const MarkerLog& log,
                                 const session::ProbeCaptures& captures, const RigCamPrior& rig_cam,
                                 const RegistrationOptions& options, const std::function<void(int, int)>& progress) {
  ProbeRegistration run;
  const int total = static_cast<int>(captures.captures.size());
  for (const session::ProbeCapture& c : captures.captures) {
    ProbePose p;
    p.index = c.probe_index;
    p.capture_timestamp_ns = c.capture_timestamp_ns;
    p.observations = log.Window(c.capture_timestamp_ns, options.window_s);
    p.rig = EstimateRigPose(rig, cams, p.observations, options);
    if (p.rig.ok) {
      ComposeProbePose(p.rig.T_world_rig, p.rig.covariance, rig_cam.T_rig_cam, rig_cam.covariance, &p.T_world_cam,
                       &p.covariance);
      if (!p.covariance.allFinite() || !p.T_world_cam.translation.allFinite()) {
        p.rig.ok = false;
        p.rig.problem = "the composed probe pose is not finite";
      }
    }
    p.rig.ok ? ++run.num_registered : ++run.num_failed;
    run.probes.push_back(std::move(p));
    if (progress) progress(static_cast<int>(run.probes.size()), total);
  }
  return run;
}

std::string ProbePosesYaml(const ProbeRegistration& run, const Rig& rig, const std::vector<WitnessCamera>& cams,
                           const RigCamPrior& rig_cam, const std::string& calibration) {
  std::ostringstream y;
  y << "format: " << kProbePosesFormat << "\n";
  y << "calibration: " << YamlQuote(calibration) << "\n";
  y << "T_rig_cam: " << PoseYaml(rig_cam.T_rig_cam) << "\n";
  y << "T_rig_cam_source: " << rig_cam.source << "\n";
  y << "num_registered: " << run.num_registered << "\n";
  y << "num_failed: " << run.num_failed << "\n";
  y << "probes:" << (run.probes.empty() ? " []" : "") << "\n";
  for (const ProbePose& p : run.probes) {
    const RigPoseEstimate& e = p.rig;
    y << "  - index: " << p.index << "\n";
    y << "    capture_timestamp_ns: " << p.capture_timestamp_ns << "\n";
    y << "    status: " << (e.ok ? "registered" : "failed") << "\n";
    y << "    problem: " << YamlQuote(e.ok ? "" : e.problem) << "\n";
    y << "    motion_mm: " << Num(Clean(e.motion_m * 1e3)) << "\n";
    if (e.ok) {
      y << "    T_world_cam: " << PoseYaml(p.T_world_cam) << "\n";
      y << "    T_world_rig: " << PoseYaml(e.T_world_rig) << "\n";
      std::vector<double> sigma(6), cov(36);
      for (int i = 0; i < 6; ++i) sigma[i] = std::sqrt(std::max(0.0, Clean(p.covariance(i, i))));
      for (int i = 0; i < 36; ++i) cov[i] = Clean(p.covariance(i / 6, i % 6));
      y << "    pose_sigma: " << YamlList(sigma) << "\n";
      y << "    covariance: " << YamlList(cov) << "\n";
      y << "    sigma_deg: " << Num(std::sqrt(std::max(0.0, p.covariance.topLeftCorner<3, 3>().trace())) * kRadToDeg)
        << "\n";
      y << "    sigma_mm: " << Num(std::sqrt(std::max(0.0, p.covariance.bottomRightCorner<3, 3>().trace())) * 1e3)
        << "\n";
      y << "    rms_px: " << Num(Clean(e.rms_px)) << "\n";
      y << "    frames: " << e.frames << "\n";
      y << "    cameras: [";
      for (std::size_t i = 0; i < e.cameras.size(); ++i) y << (i ? ", " : "") << cams[e.cameras[i]].id;
      y << "]\n";
      y << "    markers:\n";
      for (std::size_t m = 0; m < rig.markers.size(); ++m) {
        std::set<int> mc;
        int n = 0;
        double ss = 0;
        for (std::size_t u = 0; u < e.used.size(); ++u) {
          if (e.used[u].marker != static_cast<int>(m)) continue;
          mc.insert(p.observations[e.used[u].observation].camera);
          ++n;
          ss += e.residual_px[u].squaredNorm();
        }
        if (n == 0) continue;
        y << "      - {id: " << rig.markers[m].id << ", position_m: " << Vec3Yaml(e.marker_world[m]) << ", cameras: [";
        bool first = true;
        for (int c : mc) {
          y << (first ? "" : ", ") << cams[c].id;
          first = false;
        }
        y << "], observations: " << n << ", rms_px: " << Num(std::sqrt(ss / n)) << "}\n";
      }
    }
    y << "    rejected:" << (e.rejected.empty() ? " []" : "") << "\n";
    for (const auto& [i, reason] : e.rejected) {
      if (i < 0 || i >= static_cast<int>(p.observations.size())) continue;
      const MarkerObservation& o = p.observations[i];
      const bool cam_ok = o.camera >= 0 && o.camera < static_cast<int>(cams.size());
      y << "      - {camera: " << (cam_ok ? cams[o.camera].id : std::string("?"))
        << ", color_class: " << YamlQuote(o.color_class) << ", frame_index: " << o.frame_index
        << ", x: " << Num(Clean(o.uv_px.x())) << ", y: " << Num(Clean(o.uv_px.y())) << ", reason: " << YamlQuote(reason)
        << "}\n";
    }
  }
  return y.str();
}

namespace {

// Probe positions from above (world x right, y up) with 3σ ellipses (magnified to be visible), witness cameras.
cv::Mat PositionsPlot(const ProbeRegistration& run, const std::vector<WitnessCamera>& cams) {
  const int size = 800, margin = 60;
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  auto extend = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  };
  for (const WitnessCamera& c : cams) extend(c.T_world_cam.translation);
  for (const ProbePose& p : run.probes)
    if (p.rig.ok) extend(p.T_world_cam.translation);
  if (!(lo.x() <= hi.x())) lo = hi = Eigen::Vector2d::Zero();
  const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1.0});
  const double scale = (size - 2 * margin) / span;
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  auto px = [&](const Eigen::Vector3d& p) {
    return cv::Point(static_cast<int>(std::lround(0.5 * size + (p.x() - mid.x()) * scale)),
                     static_cast<int>(std::lround(0.5 * size - (p.y() - mid.y()) * scale)));
  };
  // Magnification: the largest 3σ semi-axis drawn 15 px long.
  double max_axis = 0;
  for (const ProbePose& p : run.probes) {
    if (!p.rig.ok) continue;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(p.covariance.block<2, 2>(3, 3));
    max_axis = std::max(max_axis, 3 * std::sqrt(std::max(0.0, es.eigenvalues()(1))));
  }
  const double magnify = max_axis > 0 ? std::max(1.0, 15.0 / (max_axis * scale)) : 1.0;
  cv::rectangle(img, {margin, margin}, {size - margin, size - margin}, report::GridColour());
  for (std::size_t c = 0; c < cams.size(); ++c) {
    const cv::Point q = px(cams[c].T_world_cam.translation);
    cv::drawMarker(img, q, report::SeriesColour(static_cast<int>(c)), cv::MARKER_TRIANGLE_UP, 14, 2, cv::LINE_AA);
    cv::putText(img, cams[c].id, q + cv::Point(8, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45, report::Ink(), 1, cv::LINE_AA);
  }
  for (const ProbePose& p : run.probes) {
    if (!p.rig.ok) continue;
    const cv::Point q = px(p.T_world_cam.translation);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(p.covariance.block<2, 2>(3, 3));
    const Eigen::Vector2d ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt() * 3 * magnify * scale;
    const Eigen::Vector2d axis = es.eigenvectors().col(1);
    const double angle = -std::atan2(axis.y(), axis.x()) * kRadToDeg;  // image y points down
    cv::ellipse(img, q, cv::Size(std::max(1, static_cast<int>(ev(1))), std::max(1, static_cast<int>(ev(0)))), angle, 0,
                360, report::InlierColour(), 1, cv::LINE_AA);
    cv::circle(img, q, 2, report::Ink(), cv::FILLED, cv::LINE_AA);
    cv::putText(img, std::to_string(p.index), q + cv::Point(4, 12), cv::FONT_HERSHEY_SIMPLEX, 0.3, report::Ink(), 1,
                cv::LINE_AA);
  }
  cv::putText(img,
              "probe positions from above (world x right, y up), " + std::to_string(run.num_registered) +
                  " registered, " + std::to_string(run.num_failed) + " failed",
              {margin, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.5, report::Ink(), 1, cv::LINE_AA);
  cv::putText(
      img,
      "3-sigma ellipses x" + Fixed(magnify, 0) + "; triangles: witness cameras; frame " + Fixed(span, 1) + " m across",
      {margin, size - 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, report::Ink(), 1, cv::LINE_AA);
  return img;
}

// One residual panel per witness camera, three to a row.
cv::Mat ResidualsPlot(const ProbeRegistration& run, const std::vector<WitnessCamera>& cams) {
  const int panel = 360, cols = 3;
  const int n = std::max<int>(1, static_cast<int>(cams.size()));
  const int rows = (n + cols - 1) / cols;
  cv::Mat img(rows * panel, cols * panel, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int c = 0; c < static_cast<int>(cams.size()); ++c) {
    std::vector<report::ResidualPoint> points;
    double ss = 0;
    int rejected = 0;
    for (const ProbePose& p : run.probes) {
      for (std::size_t u = 0; u < p.rig.used.size(); ++u) {
        if (p.observations[p.rig.used[u].observation].camera != c) continue;
        points.push_back({p.rig.residual_px[u], true});
        ss += p.rig.residual_px[u].squaredNorm();
      }
      for (const auto& [i, reason] : p.rig.rejected)
        if (i >= 0 && i < static_cast<int>(p.observations.size()) && p.observations[i].camera == c) ++rejected;
    }
    const double rms = points.empty() ? 0.0 : std::sqrt(ss / points.size());
    const cv::Mat one = report::ResidualScatter(points, rms, cams[c].id + ": marker reprojection errors (px)",
                                                "RMS " + Fixed(rms, 3) + " px, " + std::to_string(points.size()) +
                                                    " used, " + std::to_string(rejected) + " rejected",
                                                panel);
    one.copyTo(img(cv::Rect((c % cols) * panel, (c / cols) * panel, panel, panel)));
  }
  return img;
}

}  // namespace

std::vector<std::string> WriteRegistrationOutputs(const ProbeRegistration& run, const Rig& rig,
                                                  const std::vector<WitnessCamera>& cams, const RigCamPrior& rig_cam,
                                                  const std::string& calibration, const std::filesystem::path& dir) {
  report::CreateReportDir(dir);
  std::vector<std::string> files;
  WriteTextFileAtomically(dir / kProbePosesFile, ProbePosesYaml(run, rig, cams, rig_cam, calibration));
  files.push_back(kProbePosesFile);
  const std::filesystem::path report_dir = dir / kRegistrationReportDir;
  report::CreateReportDir(report_dir);
  report::WritePng(PositionsPlot(run, cams), report_dir / "positions.png");
  report::WritePng(ResidualsPlot(run, cams), report_dir / "residuals.png");
  files.push_back(std::string(kRegistrationReportDir) + "/positions.png");
  files.push_back(std::string(kRegistrationReportDir) + "/residuals.png");
  return files;
}

}  // namespace lightcap::reg
