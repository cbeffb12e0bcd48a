// Writes a simulated session folder: session.yaml, studio.yaml, the log, probe files, truth, images.
#include "sim/session_writer.h"

#include <algorithm>

#include "common/session/handeye_files.h"
#include "common/session/probe_files.h"
#include "common/session/response_file.h"
#include "common/session/session_log.h"
#include "common/session/truth.h"
#include "common/studio/studio_yaml.h"
#include "sim/features.h"
#include "sim/image_output.h"
#include "sim/render/bracket.h"
#include "sim/studio_generator.h"

namespace lightcap::sim {
namespace {

std::string RelativeTo(const session::SessionPaths& paths, const std::filesystem::path& p) {
  return std::filesystem::relative(p, paths.root()).generic_string();
}

}  // namespace

std::string SimulationSummary::ToText() const {
  std::string out;
  out += "cameras: " + std::to_string(cameras) + " (" + std::to_string(witness_cameras) + " witness)\n";
  out += "calibration views: " + std::to_string(views) + "\n";
  out += "probe captures: " + std::to_string(captures) + ", lamps: " + std::to_string(lamps) +
         ", blobs: " + std::to_string(blobs) + "\n";
  out += "log records: " + std::to_string(records) + " (" + std::to_string(feature_frames) + " feature frames, " +
         std::to_string(moving_frames) + " with the rig moving)\n";
  out += "files: " + std::to_string(files.size()) + " (" + std::to_string(images) + " images)\n";
  return out;
}

SimulationSummary WriteSession(const Scenario& scenario, const SimulationOptions& options,
                               const std::filesystem::path& out_dir, const ProgressCallback& progress) {
  const session::SessionPaths paths(out_dir);
  session::PrepareSessionFolder(out_dir, options.replace_existing);
  const bool images = options.level == session::SimulationLevel::kImages;
  const auto report = [&](std::string_view stage, int done, int total) {
    if (progress) progress(SimulationProgress{stage, done, total});
  };

  report("generating the studio", 0, 1);
  GeneratedStudio generated = GenerateStudio(scenario);
  const std::vector<ProbeCaptureFiles> probe_files =
      images ? PlannedProbeFiles(scenario, generated) : std::vector<ProbeCaptureFiles>{};
  report("simulating features", 0, 1);
  const SimulatedFeatures features = SimulateFeatures(scenario, generated, options.level, probe_files);
  for (std::size_t i = 0; i < features.blob_lamps.size(); ++i)
    generated.truth.probes[i].blob_lamps = features.blob_lamps[i];

  SimulationSummary summary;
  summary.warnings = generated.warnings;
  for (const session::TruthCamera& c : generated.truth.cameras)
    summary.witness_cameras += c.role == CameraRole::kWitness;
  summary.cameras = static_cast<int>(generated.truth.cameras.size());
  summary.views = static_cast<int>(generated.truth.views.size());
  summary.captures = static_cast<int>(generated.truth.probes.size());
  summary.lamps = static_cast<int>(generated.truth.lamps.size());
  summary.feature_frames = features.feature_frames;
  summary.moving_frames = features.moving_frames;
  for (const session::ProbeBlobList& p : features.blobs.probes) summary.blobs += p.blobs.size();

  session::SessionInfo info;
  info.kind = session::SessionKind::kSimulated;
  info.name = scenario.name;
  info.level = options.level;
  info.scenario = std::filesystem::path(scenario.file_name).filename().string();
  info.seed = scenario.seed;
  info.start_time_ns = scenario.start_time_ns;
  info.lightcap_version = LIGHTCAP_VERSION;
  session::WriteSessionInfo(info, paths.SessionYaml());
  SaveStudio(HostStudio(scenario, generated.truth), paths.StudioYaml());

  if (options.write_log) {
    // The whole log is made at once: fsync once at the end, not per 256 records.
    session::SessionLogWriter log(paths.FeaturesLog(), wire::FsyncPolicy{0, 0});
    for (const v1::SessionRecord& record : features.records) log.Append(record);
    log.Close();
    summary.records = features.records.size();
  }

  session::ProbeCaptures captures;
  for (const session::TruthCamera& c : generated.truth.cameras) {
    if (c.role == CameraRole::kProbe) captures.camera_id = c.id;
  }
  for (const session::TruthProbe& p : generated.truth.probes) {
    session::ProbeCapture capture;
    capture.probe_index = p.index;
    capture.capture_timestamp_ns = p.capture_timestamp_ns;
    if (images) {
      capture.hdr_file = session::SessionPaths::RelativeProbeHdr(
          p.index, scenario.probe_exposure.hdr_format == HdrFormat::kOpenExr ? ".exr" : ".hdr");
      const ProbeCaptureFiles& files = probe_files[static_cast<std::size_t>(p.index)];
      for (std::size_t k = 0; k < files.exposure_times_s.size(); ++k) {
        capture.brackets.push_back({files.image_files[k], files.exposure_times_s[k]});
      }
    }
    captures.captures.push_back(std::move(capture));
  }
  session::WriteProbeCaptures(captures, paths.CapturesYaml());
  if (!images) session::WriteProbeBlobs(features.blobs, paths.BlobsYaml());
  if (images && !scenario.probe_exposure.exposure_times_s.empty()) {
    // The brackets' camera response, as a calibrated camera would have it (lightcap blobs merges with it).
    const CameraResponse& response = scenario.probe_exposure.response;
    session::ProbeResponse r;
    r.camera_id = captures.camera_id;
    r.bits = response.bits;
    r.gain = response.gain;
    r.source = "simulated";
    for (int z = 0; z < response.MaxDn(); ++z) r.exposure_of_dn.push_back(ExposureOfDn(response, z));
    double clip = 0.0, unused = 0.0;
    ExposureIntervalOfDn(response, response.MaxDn(), &clip, &unused);
    r.exposure_of_dn.push_back(clip);
    session::WriteProbeResponse(r, paths.ProbeResponseYaml());
  }

  if (generated.truth.hand_eye) {
    std::filesystem::create_directories(paths.HandEyeDir());
    session::ProbeCaptures stations;
    stations.camera_id = captures.camera_id;
    for (const session::TruthProbe& p : generated.truth.hand_eye->stations) {
      session::ProbeCapture capture;
      capture.probe_index = p.index;
      capture.capture_timestamp_ns = p.capture_timestamp_ns;
      stations.captures.push_back(std::move(capture));
    }
    session::WriteProbeCaptures(stations, paths.HandEyeCapturesYaml());
    if (!images) session::WriteHandEyePoints(features.handeye_points, paths.HandEyePointsYaml());
  }

  std::filesystem::create_directories(paths.TruthDir());
  session::WriteTruth(generated.truth, paths.TruthYaml());

  if (images) {
    std::vector<std::string> image_files;
    WriteImages(
        scenario, generated, paths, probe_files,
        [&](const char* stage, int done, int total) { report(stage, done, total); }, &image_files);
    summary.images = image_files.size();
  }
  std::error_code ec;
  for (const std::filesystem::directory_entry& e : std::filesystem::recursive_directory_iterator(out_dir, ec)) {
    if (e.is_regular_file(ec)) summary.files.push_back(RelativeTo(paths, e.path()));
  }
  std::sort(summary.files.begin(), summary.files.end());
  return summary;
}

}  // namespace lightcap::sim
