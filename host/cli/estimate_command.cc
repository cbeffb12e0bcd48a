// lightcap estimate: every light of a session from its probe blobs and poses (docs/lights.md, DESIGN §2.3, §2.5).
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include "common/base/error.h"
#include "common/session/probe_files.h"
#include "common/session/session_folder.h"
#include "common/session/truth.h"
#include "host/cli/commands.h"
#include "host/cli/lights_inputs.h"
#include "host/lights/light_estimator.h"
#include "host/lights/lights_file.h"
#include "host/lights/probe_views.h"
#include "host/lights/radiometric.h"
#include "host/lights/rig_offset_file.h"
#include "host/register/probe_registration.h"

namespace lightcap::cli {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct EstimateArgs {
  std::string session;
  LightsInputOptions in;  // blobs, poses, σs
  std::string out;        // default SESSION/out/lights.json
  double gate_sigma = 5.0;
  double match_angle_deg = 1.0;
  std::string lux;  // E@D[:LIGHT]
  bool refine_rig = false, no_refine_rig = false;
  std::string hand_eye;  // the hand-eye result registration used (default SESSION/out/hand_eye.yaml)
};

bool SamePose(const Rigid3d& a, const Rigid3d& b) {
  return (a.translation - b.translation).norm() <= 1e-9 && a.rotation.angularDistance(b.rotation) <= 1e-9;
}

// The prior of the rig offset's refinement (docs/lights.md "Rig offset"): the T_rig_cam probe_poses.yaml was
// registered with, and its σ from where registration took it — hand_eye.yaml's covariance, or studio.yaml's
// T_rig_cam_sigma, or (none stated) the default nominal σ with nothing composed into the poses.
lights::RigOffsetPrior RigPriorOf(const session::SessionPaths& paths, const LightsInputs& in,
                                  const std::string& hand_eye_arg) {
  const std::string poses = in.poses_path.string();
  if (!in.views.T_rig_cam) throw InputError(poses + ": T_rig_cam: missing (the rig offset's refinement needs it)");
  lights::RigOffsetPrior p;
  p.T_rig_cam = *in.views.T_rig_cam;
  if (in.views.T_rig_cam_source == "hand_eye") {
    const std::filesystem::path file =
        hand_eye_arg.empty() ? paths.OutDir() / reg::kHandEyeFile : std::filesystem::path(hand_eye_arg);
    const reg::RigCamPrior he = reg::ReadHandEyeFile(file);
    if (!SamePose(he.T_rig_cam, p.T_rig_cam))
      throw InputError(file.string() + ": T_rig_cam: not the one " + poses +
                       " was registered with (pass the hand-eye file register used with --hand-eye FILE)");
    p.covariance = p.composed_covariance = he.covariance;
    p.source = "hand_eye";
    return p;
  }
  if (in.views.T_rig_cam_source != "studio")
    throw InputError(poses + ": T_rig_cam_source: '" + in.views.T_rig_cam_source + "' (hand_eye or studio)");
  const Rig& rig = *in.studio.rig;
  if (!rig.T_rig_cam || !SamePose(*rig.T_rig_cam, p.T_rig_cam))
    throw InputError(poses + ": T_rig_cam: not studio.yaml's rig.T_rig_cam (re-run lightcap register)");
  if (rig.T_rig_cam_sigma) {
    const double r = rig.T_rig_cam_sigma->rotation_rad, t = rig.T_rig_cam_sigma->translation_m;
    p.covariance.diagonal() << r * r, r * r, r * r, t * t, t * t, t * t;
    p.composed_covariance = p.covariance;
    p.source = "studio";
  } else {
    p.covariance = lights::DefaultRigOffsetCovariance();
    p.source = "studio, default sigma";
  }
  return p;
}

// On by default when the poses were registered with studio.yaml's nominal T_rig_cam (no hand-eye result: a CAD
// value or a tape measure, biasing every light by tens of mm); off with a hand-eye result or the truth's poses.
bool RefineRigByDefault(const EstimateArgs& args, const LightsInputs& in) {
  if (args.refine_rig) {
    if (args.in.truth_poses)
      throw InputError("--refine-rig: needs registered poses (probe_poses.yaml), not --truth-poses");
    return true;
  }
  return !args.no_refine_rig && !args.in.truth_poses && in.views.T_rig_cam_source == "studio";
}

// α of the probe lens: SESSION/out/radiometric.yaml (lightcap radiometric) when present, else studio.yaml's
// radiometric_alpha, else none (EstimateLights warns and uses 0).
std::optional<double> RadiometricAlphaOf(const session::SessionPaths& paths, const Studio& studio,
                                         const std::string& probe_id) {
  const std::filesystem::path file = paths.OutDir() / lights::kRadiometricFile;
  if (std::filesystem::exists(file)) {
    const lights::RadiometricAlpha a = lights::ReadRadiometricFile(file);
    if (a.camera_id != probe_id)
      throw InputError(InputLocation{file.string(), 0, "camera_id"},
                       "'" + a.camera_id + "' is not the studio's probe camera '" + probe_id + "'");
    std::fprintf(stderr, "lightcap: alpha %.5g (sigma %.2g) from %s\n", a.alpha, a.alpha_sigma, file.string().c_str());
    return a.alpha;
  }
  return studio.radiometric_alpha;
}

// "E@D" or "E@D:LIGHT" (lux, metres).
lights::PhotometricReading ParseLux(const std::string& text) {
  const std::size_t at = text.find('@');
  const std::size_t colon = text.find(':', at == std::string::npos ? 0 : at);
  lights::PhotometricReading r;
  try {
    if (at == std::string::npos) throw std::invalid_argument("no @");
    std::size_t used = 0;
    const std::string e = text.substr(0, at);
    r.illuminance_lux = std::stod(e, &used);
    if (used != e.size()) throw std::invalid_argument("E");
    const std::string d = text.substr(at + 1, colon == std::string::npos ? std::string::npos : colon - at - 1);
    r.distance_m = std::stod(d, &used);
    if (used != d.size()) throw std::invalid_argument("D");
  } catch (const std::exception&) {
    throw InputError("--lux: '" + text + "' is not E@D or E@D:LIGHT (illuminance in lux @ distance in m)");
  }
  if (colon != std::string::npos) r.light_id = text.substr(colon + 1);
  return r;
}

int Run(const EstimateArgs& args) {
  const session::SessionPaths paths(args.session);
  const LightsInputs in = ReadLightsInputs(paths, args.in);
  const StudioCamera& probe = in.probe;
  const session::ProbeBlobs& blobs = in.blobs;
  const lights::ProbeViewList& views = in.views;
  const std::optional<double> alpha = RadiometricAlphaOf(paths, in.studio, probe.id);

  lights::EstimateOptions options;
  options.centroid_sigma_px = args.in.centroid_sigma_px;
  options.brightness_sigma_rel = args.in.brightness_sigma_rel;
  options.gate_sigma = args.gate_sigma;
  options.first_pass_angle_deg = args.match_angle_deg;
  if (!args.lux.empty()) options.photometric = ParseLux(args.lux);
  if (RefineRigByDefault(args, in)) options.rig_prior = RigPriorOf(paths, in, args.hand_eye);
  lights::LightEstimates e = lights::EstimateLights(probe.intrinsics, views.views, blobs, alpha, options);
  if (!views.failed.empty())
    e.warnings.insert(e.warnings.begin(), std::to_string(views.failed.size()) +
                                              " probes failed registration and take no part (" + views.failed.front() +
                                              (views.failed.size() > 1 ? ", ..." : "") + ")");
  for (const std::string& w : e.warnings) std::fprintf(stderr, "lightcap: warning: %s\n", w.c_str());

  lights::LightsFileMeta meta;
  meta.blobs = RelativeToSession(in.blobs_path, paths.root());
  meta.poses = RelativeToSession(in.poses_path, paths.root());
  meta.probe_camera = probe.id;
  meta.centroid_sigma_px = options.centroid_sigma_px;
  meta.brightness_sigma_rel = options.brightness_sigma_rel;
  meta.gate_sigma = options.gate_sigma;
  meta.match_angle_deg = options.first_pass_angle_deg;
  const std::filesystem::path out =
      args.out.empty() ? paths.OutDir() / lights::kLightsFile : std::filesystem::path(args.out);
  lights::WriteLightsFile(e, meta, out);
  std::string rig_note;
  if (e.rig_offset) {
    const std::filesystem::path rig_file = out.parent_path() / lights::kRigOffsetFile;
    lights::WriteRigOffsetFile(*e.rig_offset, *options.rig_prior, rig_file);
    char buf[200];
    std::snprintf(buf, sizeof buf, "; T_rig_cam %s (moved %.3f deg, %.2f mm; %s)",
                  e.rig_offset->refined ? "refined" : "kept", e.rig_offset->increment.head<3>().norm() * kRadToDeg,
                  e.rig_offset->increment.tail<3>().norm() * 1e3, rig_file.string().c_str());
    rig_note = buf;
  }

  for (const lights::LightEstimate& l : e.lights) {
    const Eigen::Vector3d& p = l.triangulation.position_m;
    std::printf("%s %s: position [%.4f, %.4f, %.4f] m (sigma %.2f mm), %zu probes", l.id.c_str(),
                lights::FalloffStatusName(l.status), p.x(), p.y(), p.z(),
                std::sqrt(std::max(0.0, l.triangulation.covariance.trace())) * 1e3, l.triangulation.rays.size());
    if (l.falloff.has_estimate) {
      const Eigen::Vector3d& d = l.falloff.direction;
      std::printf(", direction [%.4f, %.4f, %.4f] (sigma %.3f deg), k2 %.6g", d.x(), d.y(), d.z(),
                  l.falloff.direction_sigma_rad * kRadToDeg, l.falloff.k2);
      if (l.falloff.k1 < 0 && l.falloff.k2 > 0)
        std::printf(", beam angle %.3f deg (sigma %.3f)", l.falloff.BeamAngleRad() * kRadToDeg,
                    l.falloff.BeamAngleSigmaRad() * kRadToDeg);
      if (l.intensity_cd) std::printf(", %.6g cd", *l.intensity_cd);
    }
    std::printf("; gate %d rays, miss RMS %.3f deg (max %.3f)\n", l.num_gate_admitted, l.triangulation.rms_deg,
                l.triangulation.max_miss_deg);
  }
  std::printf(
      "%zu lights (%d not ok), %zu single-probe blobs, %d of %d blobs matched, %d probes; gate %.3g sigma, "
      "systematic floor %.3f deg (first pass %.3g deg); wrote %s%s\n",
      e.lights.size(), e.NumNotOk(), e.single_probe_lights.size(), e.num_matched_blobs, e.num_blobs, e.num_probes,
      options.gate_sigma, e.systematic_sigma_rad * kRadToDeg, e.first_pass_angle_deg, out.string().c_str(),
      rig_note.c_str());
  return e.NumNotOk() == 0 ? 0 : 1;
}

}  // namespace

void RegisterEstimateCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("estimate", "estimate every light of a session (position, direction, fall-off)");
  auto args = std::make_shared<EstimateArgs>();
  cmd->add_option("SESSION", args->session, "session folder (docs/formats.md, \"Session folder\")")->required();
  AddLightsInputOptions(cmd, &args->in);
  cmd->add_option("--out", args->out, "output file (default SESSION/out/lights.json)");
  cmd->add_option("--gate", args->gate_sigma, "matching and outlier gate in sigma (default 5)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--match-angle", args->match_angle_deg,
                  "matching's first-pass angular floor in degrees: a ray this close to a light always passes its "
                  "first gate (default 1)")
      ->check(CLI::Range(0.0, 10.0));
  CLI::Option* refine =
      cmd->add_flag("--refine-rig", args->refine_rig,
                    "refine T_rig_cam from the lights (default: on when the poses were registered with studio.yaml's "
                    "nominal T_rig_cam, off with a hand-eye result); writes rig_offset.yaml beside lights.json");
  cmd->add_flag("--no-refine-rig", args->no_refine_rig, "keep the registered T_rig_cam as it is")->excludes(refine);
  cmd->add_option(
      "--hand-eye", args->hand_eye,
      "the hand_eye.yaml registration used, for the refinement's prior (default SESSION/out/hand_eye.yaml)");
  cmd->add_option("--lux", args->lux, "lux-meter reading E@D[:LIGHT]: E lux at D m on the axis of LIGHT");
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
