// lightcap calibrate: calibrates every witness and principal camera of a session folder (docs/cli.md, DESIGN §2.1).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "common/base/error.h"
#include "common/session/session_folder.h"
#include "host/calib/calibration_report.h"
#include "host/calib/calibrator.h"
#include "host/calib/session_input.h"
#include "host/cli/commands.h"

namespace lightcap::cli {
namespace {

struct CalibrateArgs {
  std::string session;
  std::string out;  // default SESSION/out
  int floor_view = 0;
  bool no_floor_view = false;
  double sigma_px = 0.5;
  bool per_camera_intrinsics = false;
};

int Run(const CalibrateArgs& args) {
  const session::SessionPaths paths(args.session);
  const Studio studio = session::ReadSessionStudio(paths);
  calib::SessionInputOptions input;
  input.floor_view = args.no_floor_view ? std::nullopt : std::optional<int>(args.floor_view);
  input.default_sigma_px = args.sigma_px;
  calib::SessionInputReport report;
  std::fprintf(stderr, "reading %s\n", paths.LogDir().string().c_str());
  const calib::CalibrationData data = calib::ReadSessionObservations(paths, studio, input, &report);
  std::fprintf(stderr, "%d cameras, %d views, %d detections (%d from images); log: %s\n", data.NumCameras(),
               report.views, report.detections + report.image_detections, report.image_detections,
               report.log_summary.c_str());
  for (const std::string& n : report.notes) std::fprintf(stderr, "lightcap: note: %s\n", n.c_str());
  if (!report.missing.empty()) std::fprintf(stderr, "lightcap: views missing: %s\n", report.missing.c_str());
  calib::CalibrationOptions options;
  options.joint_intrinsics = !args.per_camera_intrinsics;
  options.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  const calib::CalibrationResult result = calib::Calibrate(data, options);
  for (const std::string& n : result.notes) std::fprintf(stderr, "lightcap: note: %s\n", n.c_str());
  const std::filesystem::path out = args.out.empty() ? paths.OutDir() : std::filesystem::path(args.out);
  const std::vector<std::string> files = calib::WriteCalibrationOutputs(data, result, out);
  const calib::BundleAdjustmentSummary& s = result.summary;
  std::printf("calibrated %d cameras from %d views: RMS %.3f px, %zu points rejected, variance factor %.3f\n",
              data.NumCameras(), data.NumViews(), s.rms_px, s.rejected.size(), s.variance_factor);
  for (int c = 0; c < data.NumCameras(); ++c) {
    const auto& K = result.estimate.intrinsics[c];
    const Eigen::Vector3d& t = result.estimate.T_world_cam[c].translation;
    std::printf("  %-12s f %.1f %.1f px, c %.1f %.1f px, at (%.3f, %.3f, %.3f) m, RMS %.3f px over %d points\n",
                data.cameras[c].id.c_str(), K[0], K[1], K[2], K[3], t.x(), t.y(), t.z(), s.camera_rms_px[c],
                s.camera_num_points[c]);
  }
  for (const calib::LeftOutCamera& l : data.left_out)
    std::printf("  %-12s not calibrated: %s\n", l.camera_id.c_str(), l.why.c_str());
  if (!report.missing.empty()) std::printf("views missing: %s\n", report.missing.c_str());
  std::printf("wrote %zu files in %s: %s, %s, %s/\n", files.size(), out.string().c_str(), calib::kCalibrationFile,
              calib::kCalibrationSummaryFile, calib::kCalibrationReportDir);
  if (!result.usable) {
    std::fprintf(stderr, "lightcap: %s\n", result.problem.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

void RegisterCalibrateCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("calibrate", "calibrate the witness and principal cameras of a session folder");
  auto args = std::make_shared<CalibrateArgs>();
  cmd->add_option("SESSION", args->session, "session folder (docs/formats.md, \"Session folder\")")->required();
  cmd->add_option("--out", args->out, "output folder (default SESSION/out)");
  cmd->add_option("--floor-view", args->floor_view, "index of the calibration view lying on the floor (default 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--no-floor-view", args->no_floor_view, "no floor view: the world is the first camera's frame");
  cmd->add_option("--sigma", args->sigma_px, "pixel σ of detections that do not state one (default 0.5)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--per-camera-intrinsics", args->per_camera_intrinsics,
                "keep each camera's own intrinsics and adjust only the poses jointly (OpenCV's multiview procedure)");
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
