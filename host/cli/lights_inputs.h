// What the light commands (estimate, radiometric, blobs) read from a session folder, with the same defaults and
// one-line errors: the studio's probe camera, the probe blobs, the probe poses (docs/lights.md "Inputs").
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>

#include "common/session/probe_files.h"
#include "common/session/session_folder.h"
#include "common/studio/studio.h"
#include "host/lights/probe_views.h"

namespace lightcap::cli {

// The studio's probe camera (role probe, intrinsic params required); InputError naming studio.yaml otherwise.
const StudioCamera& SessionProbeCamera(const Studio& studio, const session::SessionPaths& paths);

// `blobs_arg` when given, else SESSION/out/blobs.yaml when present (the blob detector's), else
// SESSION/probes/blobs.yaml (simulated features level); its camera must be `probe_camera_id`. *used = the file read.
session::ProbeBlobs ReadSessionBlobs(const session::SessionPaths& paths, const std::string& blobs_arg,
                                     const std::string& probe_camera_id, std::filesystem::path* used);

// The truth's poses (`truth_poses`, simulated sessions), else `poses_arg`, else SESSION/out/probe_poses.yaml.
lights::ProbeViewList ReadSessionProbeViews(const session::SessionPaths& paths, const std::string& poses_arg,
                                            bool truth_poses, std::filesystem::path* used);

// The blob and pose inputs as options of `cmd`, with the defaults above, and the measurement σs: --blobs, --poses,
// --truth-poses, --centroid-sigma (px), --brightness-sigma (relative).
struct LightsInputOptions {
  std::string blobs;
  std::string poses;
  bool truth_poses = false;
  double centroid_sigma_px = 0.1;
  double brightness_sigma_rel = 0.01;
};
void AddLightsInputOptions(CLI::App* cmd, LightsInputOptions* options);

// Everything of the above for one command: the studio, its probe camera, the blobs and the probe poses.
struct LightsInputs {
  Studio studio;
  StudioCamera probe;
  session::ProbeBlobs blobs;
  std::filesystem::path blobs_path;
  lights::ProbeViewList views;
  std::filesystem::path poses_path;
};
LightsInputs ReadLightsInputs(const session::SessionPaths& paths, const LightsInputOptions& options);

// `path` relative to the session folder when it is inside it, else as given (for the files' provenance fields).
std::string RelativeToSession(const std::filesystem::path& path, const std::filesystem::path& root);

}  // namespace lightcap::cli
