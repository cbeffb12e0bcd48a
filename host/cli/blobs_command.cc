// lightcap blobs: the light blobs of every probe image of a session (docs/lights.md "Blob detection").
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

#include "common/base/error.h"
#include "common/session/probe_files.h"
#include "common/session/response_file.h"
#include "common/session/session_folder.h"
#include "host/cli/commands.h"
#include "host/cli/lights_inputs.h"
#include "host/cli/progress_line.h"
#include "host/lights/blob_detector.h"
#include "host/probe/hdr_merge.h"
#include "host/probe/probe_image.h"

namespace lightcap::cli {
namespace {

struct BlobsArgs {
  std::string session;
  std::string out;  // default SESSION/out/blobs.yaml
  double threshold_rel = lights::BlobDetectorOptions{}.threshold_rel;
  double min_area_px = lights::BlobDetectorOptions{}.min_area_px;
  double field_of_view_deg = 190.0;
  int jobs = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 4u));
  bool from_brackets = false;  // merge the LDR brackets even where a capture has an HDR file
};

// A capture's LDR brackets merged with the probe camera's response (host/probe/hdr_merge.h): the radiance and the
// "clipped in the shortest exposure" mask for the blob detector.
probe::HdrMerge MergeCapture(const session::SessionPaths& paths, const session::ProbeCapture& capture,
                             const probe::ResponseTable& response) {
  std::vector<probe::Exposure> exposures;
  for (const session::ProbeBracket& b : capture.brackets) {
    const std::filesystem::path path = paths.Resolve(b.file);
    if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such file");
    cv::Mat image = probe::ReadBracketImage(path);
    if ((image.type() == CV_8UC3) != (response.max_dn <= 255))
      throw InputError(path.string() + ": " + (image.type() == CV_8UC3 ? "8" : "16") +
                       "-bit exposure, but the probe response (probes/response.yaml) has max DN " +
                       std::to_string(response.max_dn));
    exposures.push_back({std::move(image), b.exposure_time_s});
  }
  try {
    return probe::MergeBrackets(exposures, response);
  } catch (const std::invalid_argument& e) {
    throw InputError(paths.CapturesYaml().string() + ": probe " + std::to_string(capture.probe_index) + ": " + e.what());
  }
}

int Run(const BlobsArgs& args) {
  const session::SessionPaths paths(args.session);
  const Studio studio = session::ReadSessionStudio(paths);
  const StudioCamera& probe = SessionProbeCamera(studio, paths);
  if (!std::filesystem::exists(paths.CapturesYaml()))
    throw InputError(paths.CapturesYaml().string() + ": no probe captures");
  const session::ProbeCaptures captures = session::ReadProbeCaptures(paths.CapturesYaml());
  if (captures.camera_id != probe.id)
    throw InputError(InputLocation{paths.CapturesYaml().string(), 0, "camera_id"},
                     "'" + captures.camera_id + "' is not the studio's probe camera '" + probe.id + "'");
  // Which captures merge brackets: those without an HDR file, or all with --from-brackets. They need the response.
  bool any_merge = false;
  for (const session::ProbeCapture& c : captures.captures) {
    const bool merge = args.from_brackets || c.hdr_file.empty();
    if (merge && c.brackets.empty())
      throw InputError(
          InputLocation{paths.CapturesYaml().string(), 0, "captures[" + std::to_string(c.probe_index) + "]"},
          "probe " + std::to_string(c.probe_index) + " has " +
              (c.hdr_file.empty() ? "neither a linear HDR image nor LDR brackets" : "no LDR brackets to merge"));
    any_merge = any_merge || merge;
  }
  probe::ResponseTable response;
  if (any_merge) {
    if (!std::filesystem::exists(paths.ProbeResponseYaml()))
      throw InputError(paths.ProbeResponseYaml().string() +
                       ": no probe camera response, needed to merge the brackets (docs/capture.md \"Camera response\")");
    const session::ProbeResponse r = session::ReadProbeResponse(paths.ProbeResponseYaml());
    response.max_dn = (1 << r.bits) - 1;
    response.gain = r.gain;
    response.exposure_of_dn = r.exposure_of_dn;
    std::string bad;
    if (!response.Check(&bad)) throw InputError(paths.ProbeResponseYaml().string() + ": " + bad);
  }

  lights::BlobDetectorOptions options;
  options.threshold_rel = args.threshold_rel;
  options.min_area_px = args.min_area_px;
  options.max_field_angle_rad = 0.5 * args.field_of_view_deg * std::numbers::pi / 180.0;
  std::string why;
  if (!options.Check(&why)) throw InputError("blobs: " + why);

  // Probes are independent: `jobs` workers take the next capture (reading an image is single-threaded and the
  // page faults of its fresh buffers cost as much as the detection); results go to their capture's slot, so the
  // file is the same for any number of workers, and the error of the first failing capture (in file order) wins.
  const std::size_t n = captures.captures.size();
  std::vector<lights::BlobDetection> detections(n);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  ProgressLine progress;
  int done = 0;
  const auto work = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      const session::ProbeCapture& c = captures.captures[i];
      try {
        if (args.from_brackets || c.hdr_file.empty()) {
          const probe::HdrMerge merged = MergeCapture(paths, c, response);
          detections[i] = lights::DetectBlobs(merged.radiance, probe.intrinsics, options, merged.saturated,
                                              paths.CapturesYaml().string() + ": probe " +
                                                  std::to_string(c.probe_index) + " (merged brackets)");
        } else {
          const std::filesystem::path path = paths.Resolve(c.hdr_file);
          detections[i] = lights::DetectBlobs(probe::ReadProbeImage(path), probe.intrinsics, options, {}, path.string());
        }
      } catch (...) {
        errors[i] = std::current_exception();
        next = n;  // stop taking new captures
      }
      const std::lock_guard<std::mutex> lock(progress_mutex);
      progress.Update("probe blobs", ++done, static_cast<int>(n),
                      std::to_string(detections[i].blobs.size()) + " blobs in probe " + std::to_string(c.probe_index));
    }
  };
  const int jobs = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(args.jobs), n));
  std::vector<std::thread> workers;
  for (int k = 1; k < jobs; ++k) workers.emplace_back(work);
  work();
  for (std::thread& t : workers) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);

  session::ProbeBlobs blobs;
  blobs.camera_id = probe.id;
  int total = 0, rejected = 0, hot = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const lights::BlobDetection& d = detections[i];
    blobs.probes.push_back({captures.captures[i].probe_index, d.blobs});
    total += static_cast<int>(d.blobs.size());
    rejected += d.rejected_border + d.rejected_small + d.rejected_dim + d.rejected_dark;
    hot += d.hot_pixels;
  }
  const std::filesystem::path out = args.out.empty() ? paths.OutBlobsYaml() : std::filesystem::path(args.out);
  session::WriteProbeBlobs(blobs, out);
  std::printf("%d blobs in %zu probes (%d components rejected, %d hot pixels); wrote %s\n", total, blobs.probes.size(),
              rejected, hot, out.string().c_str());
  return 0;
}

}  // namespace

void RegisterBlobsCommand(CLI::App& app, CommandAction* action) {
  CLI::App* cmd = app.add_subcommand("blobs", "detect the light blobs of every probe image of a session");
  auto args = std::make_shared<BlobsArgs>();
  cmd->add_option("SESSION", args->session, "session folder (docs/formats.md, \"Session folder\")")->required();
  cmd->add_option("--out", args->out, "output file (default SESSION/out/blobs.yaml)");
  cmd->add_option("--threshold", args->threshold_rel,
                  "threshold relative to the image's robust maximum, clamped to 4-16x the background (default 0.01)")
      ->check(CLI::Range(1e-9, 0.999999));
  cmd->add_option("--min-area", args->min_area_px, "smallest blob, pixels at the threshold (default 9)")
      ->check(CLI::Range(1.0, 1e9));
  cmd->add_option("--field-of-view", args->field_of_view_deg,
                  "the probe lens's image circle, full angle in degrees (default 190)")
      ->check(CLI::Range(1.0, 360.0));
  cmd->add_flag("--from-brackets", args->from_brackets,
                "merge every capture's LDR brackets (with probes/response.yaml) even where it has an HDR file");
  cmd->add_option("--jobs", args->jobs,
                  "probe images processed at once (default: the machine's cores, at most 4; each full-resolution "
                  "24 MP image takes ~1 GB while it is processed)")
      ->check(CLI::Range(1, 64));
  cmd->callback([action, args] { *action = [args] { return Run(*args); }; });
}

}  // namespace lightcap::cli
