// lightcap handeye: calibrates T_rig_cam from a session's hand-eye phase (docs/registration.md, DESIGN §2.2).
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include "common/base/error.h"
#include "common/session/session_folder.h"
#include "host/cli/commands.h"
#include "host/register/hand_eye.h"
#include "host/register/probe_registration.h"

namespace lightcap::cli {
namespace {

struct HandEyeArgs {
  std::string session;
  std::string calibration;  // default SESSION/out/calibration.yaml
  std::string out;          // default SESSION/out
  double window_s = 1.0;
};

int Run(const HandEyeArgs& args) {
  const session::SessionPaths paths(args.session);
  const Studio studio = session::ReadSessionStudio(paths);
  const std::vector<reg::WitnessCamera> cams = reg::LoadSessionWitnesses(
      paths, studio, args.calibration.empty() ? std::nullopt : std::optional<std::filesystem::path>(args.calibration),
      nullptr);
  host::HandEyeOptions options;
  options.window_s = args.window_s;
  const host::HandEyeInput input = host::ReadHandEyeInput(paths, studio, cams, options);
  const host::HandEyeResult r = host::SolveHandEye(input, options);
  for (const host::HandEyeStationResult& s : r.stations) {
    if (!s.used) std::fprintf(stderr, "lightcap: %s\n", s.problem.c_str());
  }
  const std::filesystem::path out = args.out.empty() ? paths.OutDir() : std::filesystem::path(args.out);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw InputError(out.string() + ": cannot create the output folder: " + ec.message());
  const std::filesystem::path file = out / "hand_eye.yaml";
  host::WriteHandEyeFile(r, file);
  const Eigen::Matrix<double, 6, 6>& c = r.covariance;
  std::printf("T_rig_cam from %d of %zu stations: σ %.4f deg, %.3f mm; RMS probe %.3f px, markers %.3f px\n",
              r.usable_stations, r.stations.size(),
              std::sqrt(c.topLeftCorner<3, 3>().trace()) * 180.0 / std::numbers::pi,
              std::sqrt(c.bottomRightCorner<3, 3>().trace()) * 1e3, r.rms_probe_px, r.rms_witness_markers_px);
  std::printf("wrote %s\n", file.string().c_str());
  return 0;
}

}  // namespace

void RegisterHandEyeCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("handeye", "calibrate T_rig_cam from the session's hand-eye phase");
  auto args = std::make_shared<HandEyeArgs>();
  cmd->add_option("SESSION", args->session, "session folder (docs/formats.md, \"Session folder\")")->required();
  cmd->add_option("--calibration", args->calibration, "witness calibration (default SESSION/out/calibration.yaml)");
  cmd->add_option("--out", args->out, "output folder (default SESSION/out)");
  cmd->add_option("--window", args->window_s, "marker window in seconds around each station (default 1.0)")
      ->check(CLI::PositiveNumber);
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
