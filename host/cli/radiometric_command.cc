// lightcap radiometric: α of the probe lens's C(θ) = αθ² + 1 from one lamp at a known position seen at many θ
// (docs/lights.md "Radiometric calibration", DESIGN §2.4).
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/session/session_folder.h"
#include "host/cli/commands.h"
#include "host/cli/lights_inputs.h"
#include "host/lights/probe_rays.h"
#include "host/lights/radiometric.h"

namespace lightcap::cli {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct RadiometricArgs {
  std::string session;
  std::string lamp;   // "X,Y,Z" metres, world
  LightsInputOptions in;  // blobs, poses, σs: as lightcap estimate
  std::string out;        // default SESSION/out/radiometric.yaml
  double max_angle_deg = 0.5;
};

Eigen::Vector3d ParseLamp(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  try {
    while (std::getline(in, item, ',')) {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size() || !std::isfinite(v.back())) throw std::invalid_argument(item);
    }
  } catch (const std::exception&) {
    v.clear();
  }
  if (v.size() != 3) throw InputError("--lamp: '" + text + "' is not X,Y,Z (the lamp's position in metres, world)");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

int Run(const RadiometricArgs& args) {
  const Eigen::Vector3d lamp = ParseLamp(args.lamp);
  const session::SessionPaths paths(args.session);
  const LightsInputs in = ReadLightsInputs(paths, args.in);
  const StudioCamera& probe = in.probe;
  const session::ProbeBlobs& blobs = in.blobs;
  const lights::ProbeViewList& views = in.views;
  int without_pose = 0;
  const std::vector<lights::BlobRay> rays =
      lights::BuildRays(probe.intrinsics, views.views, blobs, args.in.centroid_sigma_px, &without_pose);
  lights::RadiometricOptions options;
  options.max_angle_to_lamp_rad = args.max_angle_deg / kRadToDeg;
  int saturated = 0;
  const std::vector<lights::RadiometricSample> samples =
      lights::CollectRadiometricSamples(rays, views.views, lamp, options, &saturated);
  if (saturated > 0)
    std::fprintf(stderr, "lightcap: warning: %d of the lamp's blobs are saturated and take no part\n", saturated);
  if (without_pose > 0)
    std::fprintf(stderr, "lightcap: warning: %d probes without a pose take no part\n", without_pose);
  const lights::RadiometricFit fit = lights::FitRadiometricAlpha(samples, args.in.brightness_sigma_rel);
  if (!fit.ok) {
    std::fprintf(stderr, "lightcap: radiometric: %s (%zu of %zu probes saw the lamp within %.2f deg)\n",
                 fit.problem.c_str(), samples.size(), views.views.size(), args.max_angle_deg);
    return 1;
  }
  const std::filesystem::path out =
      args.out.empty() ? paths.OutDir() / lights::kRadiometricFile : std::filesystem::path(args.out);
  lights::WriteRadiometricFile(fit, probe.id, out);
  std::printf(
      "alpha %.5f 1/rad^2 (sigma %.5f) from %zu samples, theta %.1f-%.1f deg; chi2 %.1f (dof %d); C(90 deg) = %.4f\n"
      "wrote %s (lightcap estimate reads it; or set radiometric_alpha: %.5f in studio.yaml)\n",
      fit.alpha, fit.alpha_sigma, fit.samples.size(), fit.theta_min_rad * kRadToDeg, fit.theta_max_rad * kRadToDeg,
      fit.chi2, fit.dof, fit.alpha * (std::numbers::pi / 2) * (std::numbers::pi / 2) + 1, out.string().c_str(),
      fit.alpha);
  return 0;
}

}  // namespace

void RegisterRadiometricCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd =
      app.add_subcommand("radiometric", "calibrate the probe lens's brightness fall-off C(theta) = alpha theta^2 + 1");
  auto args = std::make_shared<RadiometricArgs>();
  cmd->add_option("SESSION", args->session, "session folder of the radiometric captures")->required();
  cmd->add_option("--lamp", args->lamp, "the lamp's position X,Y,Z in metres (world)")->required();
  AddLightsInputOptions(cmd, &args->in);
  cmd->add_option("--out", args->out, "output file (default SESSION/out/radiometric.yaml)");
  cmd->add_option("--max-angle", args->max_angle_deg,
                  "a blob is the lamp's when its ray passes within this angle of it, deg (default 0.5)")
      ->check(CLI::PositiveNumber);
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
