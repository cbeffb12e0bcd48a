// lightcap register: the probe camera's pose for every probe capture of a session (docs/registration.md, DESIGN §2.2).
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "common/base/error.h"
#include "common/session/probe_files.h"
#include "common/session/session_folder.h"
#include "host/cli/commands.h"
#include "host/cli/progress_line.h"
#include "host/register/probe_registration.h"

namespace lightcap::cli {
namespace {

struct RegisterArgs {
  std::string session;
  std::string calibration;  // default SESSION/out/calibration.yaml
  std::string hand_eye;     // default SESSION/out/hand_eye.yaml when present, else studio.yaml rig.T_rig_cam
  std::string out;          // default SESSION/out
  double window_s = 1.0;
  double max_motion_mm = 1.0;
  double outlier_sigma = 5.0;
};

// `path` relative to the session folder when it lies inside it ('/' separators), else as given.
std::string RelativeToSession(const std::filesystem::path& path, const std::filesystem::path& root) {
  std::error_code ec;
  const std::filesystem::path rel = std::filesystem::relative(path, root, ec);
  if (ec || rel.empty() || *rel.begin() == "..") return path.generic_string();
  return rel.generic_string();
}

int Run(const RegisterArgs& args) {
  const session::SessionPaths paths(args.session);
  const Studio studio = session::ReadSessionStudio(paths);
  if (!studio.rig) throw InputError(InputLocation{paths.StudioYaml().string(), 0, "rig"}, "the studio has no rig");
  std::filesystem::path calibration;
  const std::vector<reg::WitnessCamera> cams = reg::LoadSessionWitnesses(
      paths, studio, args.calibration.empty() ? std::nullopt : std::optional<std::filesystem::path>(args.calibration),
      &calibration);
  const reg::RigCamPrior rig_cam = reg::ResolveRigCam(
      paths, studio, args.hand_eye.empty() ? std::nullopt : std::optional<std::filesystem::path>(args.hand_eye));
  const session::ProbeCaptures captures = session::ReadProbeCaptures(paths.CapturesYaml());
  reg::RegistrationOptions options;
  options.window_s = args.window_s;
  options.max_motion_m = args.max_motion_mm * 1e-3;
  options.outlier_sigma = args.outlier_sigma;
  std::string why;
  if (!options.Check(&why)) throw InputError("register options: " + why);

  std::fprintf(stderr, "reading %s\n", paths.LogDir().string().c_str());
  const reg::MarkerLog log(paths, cams, options.default_sigma_px);
  ProgressLine progress;
  const reg::ProbeRegistration run =
      reg::RegisterProbes(*studio.rig, cams, log, captures, rig_cam, options,
                          [&](int done, int total) { progress.Update("registering probes", done, total); });
  for (const reg::ProbePose& p : run.probes) {
    if (!p.rig.ok) std::fprintf(stderr, "lightcap: probe %d: %s\n", p.index, p.rig.problem.c_str());
  }
  const std::filesystem::path out = args.out.empty() ? paths.OutDir() : std::filesystem::path(args.out);
  const std::vector<std::string> files =
      reg::WriteRegistrationOutputs(run, *studio.rig, cams, rig_cam, RelativeToSession(calibration, paths.root()), out);
  double worst_deg = 0, worst_mm = 0, rms_ss = 0;
  int rms_n = 0;
  for (const reg::ProbePose& p : run.probes) {
    if (!p.rig.ok) continue;
    worst_deg = std::max(worst_deg, std::sqrt(p.covariance.topLeftCorner<3, 3>().trace()) * 180.0 / M_PI);
    worst_mm = std::max(worst_mm, std::sqrt(p.covariance.bottomRightCorner<3, 3>().trace()) * 1e3);
    rms_ss += p.rig.rms_px * p.rig.rms_px;
    ++rms_n;
  }
  std::printf(
      "registered %d of %zu probes (%d failed) with %zu witness cameras, T_rig_cam from %s; worst σ %.4f deg, "
      "%.3f mm; marker RMS %.3f px\n",
      run.num_registered, run.probes.size(), run.num_failed, cams.size(), rig_cam.source.c_str(), worst_deg, worst_mm,
      rms_n ? std::sqrt(rms_ss / rms_n) : 0.0);
  std::printf("wrote %zu files in %s: %s, %s/\n", files.size(), out.string().c_str(), reg::kProbePosesFile,
              reg::kRegistrationReportDir);
  return run.num_failed == 0 ? 0 : 1;
}

}  // namespace

void RegisterRegisterCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("register", "register every probe capture of a session (probe camera poses)");
  auto args = std::make_shared<RegisterArgs>();
  cmd->add_option("SESSION", args->session, "session folder (docs/formats.md, \"Session folder\")")->required();
  cmd->add_option("--calibration", args->calibration, "witness calibration (default SESSION/out/calibration.yaml)");
  cmd->add_option("--hand-eye", args->hand_eye,
                  "T_rig_cam from this hand_eye.yaml (default SESSION/out/hand_eye.yaml, else studio.yaml rig)");
  cmd->add_option("--out", args->out, "output folder (default SESSION/out)");
  cmd->add_option("--window", args->window_s, "capture window in seconds around each probe capture (default 1.0)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-motion", args->max_motion_mm, "largest rig motion over the window, mm (default 1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--outlier-sigma", args->outlier_sigma, "reject detections beyond K σ (default 5)")
      ->check(CLI::PositiveNumber);
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
