// lightcap import of video files: one video per camera → calibration views at sampled instants (docs/import.md).
//
//   VideoSampling s;                      // a view every 0.5 s of the common clock
//   std::vector<ImportedCamera> cams = DetectVideos({{"w0", "w0.mp4", 0.0}, {"w1", "w1.mp4", 0.12}}, pattern, s, {});
//   WriteImportedSession("session/", studio, cams, false, ViewTimes(cams_times));
//
// The videos are decoded with OpenCV's FFmpeg backend; a frame's time is its presentation timestamp (or i / fps
// with VideoSampling::fps) plus the camera's start on the common clock. At each instant t_k = k·interval every
// camera contributes its frame nearest to t_k (none when its recording does not cover t_k, or its nearest frame is
// more than one frame period away); the pattern is detected there and in the following frame, and a detection
// whose points moved more than max_motion_px between the two is dropped as moving (cameras not genlocked see a
// moving board at different instants). A view is kept only when some camera's pattern moved at least
// min_view_change_px since the last kept view, or appeared or vanished: a board held still is one view, not one per
// instant (those would repeat one image's detection noise and shrink every σ). An instant at which no camera
// found the pattern is no view.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "host/import/session_import.h"

namespace lightcap::import {

struct VideoSource {
  std::string id;
  std::filesystem::path file;
  double start_s = 0.0;  // the video's first frame on the common clock
};

struct VideoSampling {
  double interval_s = 0.5;          // between candidate instants
  double max_motion_px = 0.3;       // largest point motion between the sampled frame and the next
  double min_view_change_px = 2.0;  // a kept view differs from the last by this much in some camera
  std::optional<double> fps;        // frame i at i / fps instead of the stream's timestamps
};

// The views of a video import, as DetectVideos leaves them: time of each kept view on the common clock.
struct VideoViews {
  std::vector<ImportedCamera> cameras;  // views[k], has_frame[k] for kept view k
  std::vector<int64_t> view_times_ns;   // instant of view k (common clock, ≥ 0)
  int instants = 0;                     // candidate instants sampled
};

// True when `path` names a file a video import reads (a regular file that is not a PNG/JPEG/TIFF image).
bool IsVideoFile(const std::filesystem::path& path);

// Decodes every video, detects the pattern at the sampled instants and keeps the distinct views. InputError naming
// the file for a video FFmpeg cannot open or decode, one without frames, timestamps that do not increase, frames of
// one video with different sizes; naming the option for an invalid VideoSampling.
VideoViews DetectVideos(const std::vector<VideoSource>& videos, const CalibrationPattern& pattern,
                        const VideoSampling& sampling, const ImportProgress& progress,
                        const PatternDetectorOptions& options = {});

}  // namespace lightcap::import
