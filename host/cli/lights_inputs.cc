// The light commands' session inputs: see lights_inputs.h.
#include "host/cli/lights_inputs.h"

#include <vector>

#include "common/base/error.h"
#include "common/session/truth.h"

namespace lightcap::cli {

const StudioCamera& SessionProbeCamera(const Studio& studio, const session::SessionPaths& paths) {
  const std::vector<const StudioCamera*> probes = studio.CamerasWithRole(CameraRole::kProbe);
  if (probes.empty() || !probes.front()->HasIntrinsicParams())
    throw InputError(InputLocation{paths.StudioYaml().string(), 0, "cameras"},
                     "no probe camera with intrinsic params (role: probe, kannala_brandt params)");
  return *probes.front();
}

session::ProbeBlobs ReadSessionBlobs(const session::SessionPaths& paths, const std::string& blobs_arg,
                                     const std::string& probe_camera_id, std::filesystem::path* used) {
  const std::filesystem::path path = !blobs_arg.empty()                            ? std::filesystem::path(blobs_arg)
                                     : std::filesystem::exists(paths.OutBlobsYaml()) ? paths.OutBlobsYaml()
                                                                                     : paths.BlobsYaml();
  if (!std::filesystem::exists(path))
    throw InputError(path.string() + ": no blobs (images level: run lightcap blobs SESSION first)");
  session::ProbeBlobs blobs = session::ReadProbeBlobs(path);
  if (blobs.camera_id != probe_camera_id)
    throw InputError(InputLocation{path.string(), 0, "camera_id"},
                     "'" + blobs.camera_id + "' is not the studio's probe camera '" + probe_camera_id + "'");
  if (used) *used = path;
  return blobs;
}

lights::ProbeViewList ReadSessionProbeViews(const session::SessionPaths& paths, const std::string& poses_arg,
                                            bool truth_poses, std::filesystem::path* used) {
  if (truth_poses) {
    const std::filesystem::path path = paths.TruthYaml();
    if (!std::filesystem::exists(path))
      throw InputError(path.string() + ": no truth (--truth-poses needs a simulated session)");
    if (used) *used = path;
    return lights::ProbeViewsFromTruth(session::ReadTruth(path));
  }
  const std::filesystem::path path =
      poses_arg.empty() ? paths.OutDir() / "probe_poses.yaml" : std::filesystem::path(poses_arg);
  if (!std::filesystem::exists(path))
    throw InputError(path.string() +
                     ": no probe poses (run lightcap register SESSION first, or pass --poses FILE or --truth-poses)");
  if (used) *used = path;
  return lights::ReadProbePosesFile(path);
}

void AddLightsInputOptions(CLI::App* cmd, LightsInputOptions* o) {
  cmd->add_option("--blobs", o->blobs, "blobs file (default SESSION/out/blobs.yaml, else SESSION/probes/blobs.yaml)");
  auto* poses = cmd->add_option("--poses", o->poses, "probe poses (default SESSION/out/probe_poses.yaml)");
  cmd->add_flag("--truth-poses", o->truth_poses, "use the simulator's true probe poses (truth/truth.yaml)")
      ->excludes(poses);
  cmd->add_option("--centroid-sigma", o->centroid_sigma_px, "sigma of a blob centroid coordinate, px (default 0.1)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--brightness-sigma", o->brightness_sigma_rel, "relative sigma of a blob brightness (default 0.01)")
      ->check(CLI::PositiveNumber);
}

LightsInputs ReadLightsInputs(const session::SessionPaths& paths, const LightsInputOptions& options) {
  LightsInputs in;
  in.studio = session::ReadSessionStudio(paths);
  in.probe = SessionProbeCamera(in.studio, paths);
  in.blobs = ReadSessionBlobs(paths, options.blobs, in.probe.id, &in.blobs_path);
  in.views = ReadSessionProbeViews(paths, options.poses, options.truth_poses, &in.poses_path);
  return in;
}

std::string RelativeToSession(const std::filesystem::path& path, const std::filesystem::path& root) {
  std::error_code ec;
  const std::filesystem::path rel = std::filesystem::relative(path, root, ec);
  if (ec || rel.empty() || *rel.begin() == "..") return path.generic_string();
  return rel.generic_string();
}

}  // namespace lightcap::cli
