// lightcap import of video files (see video_import.h, docs/import.md "Videos").
#include "host/import/video_import.h"

#include <opencv2/core/utility.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <thread>

#include "common/base/error.h"

namespace lightcap::import {
namespace {

// One video's frames: their times on its own clock (seconds) and the frame size.
struct FrameTimes {
  std::vector<double> t;
  int width = 0;
  int height = 0;
  double period = 0.0;  // median interval between frames (s); 0 for a single frame
};

cv::VideoCapture OpenVideo(const std::filesystem::path& file) {
  cv::VideoCapture cap(file.string(), cv::CAP_FFMPEG);
  if (!cap.isOpened()) throw FileError(file, "cannot open the video (not a file OpenCV's FFmpeg backend reads)");
  return cap;
}

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g s", s);
  return buf;
}

// First pass: every frame's time, without converting its pixels.
FrameTimes ScanVideo(const VideoSource& v, const VideoSampling& sampling) {
  cv::VideoCapture cap = OpenVideo(v.file);
  FrameTimes out;
  out.width = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
  out.height = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  for (int i = 0; cap.grab(); ++i) {
    const double t = sampling.fps ? i / *sampling.fps : cap.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    if (!std::isfinite(t)) throw FileError(v.file, "frame " + std::to_string(i) + " has no timestamp: give --fps");
    if (!out.t.empty() && !(t > out.t.back())) {
      throw FileError(v.file, "frame " + std::to_string(i) + "'s timestamp (" + Seconds(t) + ") is not after frame " +
                                  std::to_string(i - 1) + "'s (" + Seconds(out.t.back()) + "): give --fps");
    }
    out.t.push_back(t);
  }
  if (out.t.empty()) throw FileError(v.file, "no frame could be decoded");
  if (out.t.size() > 1) {
    std::vector<double> d;
    for (std::size_t i = 1; i < out.t.size(); ++i) d.push_back(out.t[i] - out.t[i - 1]);
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    out.period = d[d.size() / 2];
  }
  return out;
}

// The frame of `times` nearest to local time `t`, or -1 when it is more than a frame period away (or outside).
int NearestFrame(const FrameTimes& times, double t) {
  const auto it = std::lower_bound(times.t.begin(), times.t.end(), t);
  int j = static_cast<int>(it - times.t.begin());
  if (j == static_cast<int>(times.t.size()) || (j > 0 && t - times.t[j - 1] < times.t[j] - t)) --j;
  const double reach = times.period > 0 ? times.period : 0.0;
  return std::abs(times.t[j] - t) <= reach + 1e-9 ? j : -1;
}

// Largest distance between the points two detections share (by point id); +inf when they share none.
double MaxMotion(const PatternDetection& a, const PatternDetection& b) {
  std::map<int, Eigen::Vector2d> at;
  for (std::size_t i = 0; i < a.image_points.size(); ++i)
    at[a.point_ids.empty() ? static_cast<int>(i) : a.point_ids[i]] = a.image_points[i];
  double motion = -1.0;
  for (std::size_t i = 0; i < b.image_points.size(); ++i) {
    const auto it = at.find(b.point_ids.empty() ? static_cast<int>(i) : b.point_ids[i]);
    if (it != at.end()) motion = std::max(motion, (it->second - b.image_points[i]).norm());
  }
  return motion < 0 ? HUGE_VAL : motion;
}

// Second pass: decodes the video again and detects the pattern in the frames of `wanted`, in parallel batches.
std::map<int, PatternDetection> DetectFrames(const VideoSource& v, const FrameTimes& times, const std::set<int>& wanted,
                                             const CalibrationPattern& pattern, const PatternDetectorOptions& options,
                                             const ImportProgress& progress) {
  cv::VideoCapture cap = OpenVideo(v.file);
  std::map<int, PatternDetection> out;
  const std::size_t batch_size = std::max(2u, 2 * std::thread::hardware_concurrency());
  std::vector<std::pair<int, cv::Mat>> batch;
  int done = 0, found = 0;
  const auto flush = [&] {
    std::vector<PatternDetection> result(batch.size());
    cv::parallel_for_(cv::Range(0, static_cast<int>(batch.size())), [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i) result[i] = DetectPattern(batch[i].second, pattern, options);
    });
    for (std::size_t i = 0; i < batch.size(); ++i) {
      found += result[i].found;
      out[batch[i].first] = std::move(result[i]);
    }
    done += static_cast<int>(batch.size());
    if (progress) progress(v.id, done, static_cast<int>(wanted.size()), found);
    batch.clear();
  };
  const int last = wanted.empty() ? -1 : *wanted.rbegin();
  for (int i = 0; i <= last; ++i) {
    if (!cap.grab()) {
      throw FileError(v.file, "decoding stopped at frame " + std::to_string(i) + " on the second pass, the first read " +
                                  std::to_string(times.t.size()) + " frames");
    }
    if (!wanted.count(i)) continue;
    cv::Mat frame;
    if (!cap.retrieve(frame) || frame.empty()) throw FileError(v.file, "frame " + std::to_string(i) + " cannot be decoded");
    if (frame.cols != times.width || frame.rows != times.height) {
      throw FileError(v.file, "frame " + std::to_string(i) + " is " + SizeText(frame.cols, frame.rows) +
                                  ", the video is " + SizeText(times.width, times.height));
    }
    batch.emplace_back(i, std::move(frame));
    if (batch.size() == batch_size) flush();
  }
  flush();
  return out;
}

void CheckSampling(const VideoSampling& s) {
  if (!(s.interval_s > 0) || !std::isfinite(s.interval_s)) throw InputError("--view-interval: must be > 0 seconds");
  if (!(s.max_motion_px > 0) || !std::isfinite(s.max_motion_px)) throw InputError("--max-motion: must be > 0 pixels");
  if (!(s.min_view_change_px >= 0) || !std::isfinite(s.min_view_change_px))
    throw InputError("--min-view-change: must be ≥ 0 pixels");
  if (s.fps && (!(*s.fps > 0) || !std::isfinite(*s.fps))) throw InputError("--fps: must be > 0");
}

// One camera at one instant.
struct Sample {
  int frame = -1;  // -1: no frame near the instant
  PatternDetection detection;
};

// True when instant b differs from kept view a in some camera (see video_import.h).
bool Changed(const std::vector<Sample>& a, const std::vector<Sample>& b, double min_change_px) {
  for (std::size_t c = 0; c < a.size(); ++c) {
    if (a[c].detection.found != b[c].detection.found) return true;
    if (a[c].detection.found && MaxMotion(a[c].detection, b[c].detection) >= min_change_px) return true;
  }
  return false;
}

}  // namespace

bool IsVideoFile(const std::filesystem::path& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec) && !IsImageFile(path);
}

VideoViews DetectVideos(const std::vector<VideoSource>& videos, const CalibrationPattern& pattern,
                        const VideoSampling& sampling, const ImportProgress& progress,
                        const PatternDetectorOptions& options) {
  CheckSampling(sampling);
  std::vector<FrameTimes> times;
  double end = 0.0;
  for (const VideoSource& v : videos) {
    if (!(v.start_s >= 0) || !std::isfinite(v.start_s)) throw InputError("--start " + v.id + ": must be ≥ 0 seconds");
    times.push_back(ScanVideo(v, sampling));
    end = std::max(end, v.start_s + times.back().t.back());
  }
  // Every camera's sample and its following (or, for the last frame, preceding) frame at each instant.
  const int instants = static_cast<int>(std::floor(end / sampling.interval_s + 1e-9)) + 1;
  std::vector<std::vector<Sample>> samples(static_cast<std::size_t>(instants), std::vector<Sample>(videos.size()));
  std::vector<std::map<int, PatternDetection>> detected(videos.size());
  for (std::size_t c = 0; c < videos.size(); ++c) {
    std::set<int> wanted;
    for (int k = 0; k < instants; ++k) {
      const int j = NearestFrame(times[c], k * sampling.interval_s - videos[c].start_s);
      samples[static_cast<std::size_t>(k)][c].frame = j;
      if (j < 0) continue;
      wanted.insert(j);
      wanted.insert(j + 1 < static_cast<int>(times[c].t.size()) ? j + 1 : std::max(j - 1, 0));
    }
    detected[c] = DetectFrames(videos[c], times[c], wanted, pattern, options, progress);
  }
  VideoViews out;
  out.instants = instants;
  for (std::size_t c = 0; c < videos.size(); ++c) {
    ImportedCamera cam;
    cam.id = videos[c].id;
    cam.source = cam.first_file = videos[c].file;
    cam.width = times[c].width;
    cam.height = times[c].height;
    out.cameras.push_back(std::move(cam));
  }
  const std::vector<Sample>* last = nullptr;
  for (int k = 0; k < instants; ++k) {
    std::vector<Sample>& at = samples[static_cast<std::size_t>(k)];
    bool any_frame = false;
    for (std::size_t c = 0; c < videos.size(); ++c) {
      Sample& s = at[c];
      if (s.frame < 0) continue;
      any_frame = true;
      s.detection = detected[c].at(s.frame);
      const int n = s.frame + 1 < static_cast<int>(times[c].t.size()) ? s.frame + 1 : std::max(s.frame - 1, 0);
      if (s.detection.found && n != s.frame && MaxMotion(s.detection, detected[c].at(n)) > sampling.max_motion_px) {
        s.detection = PatternDetection{};
        s.detection.message = "the pattern moved between two frames";
        ++out.cameras[c].num_moving;
      }
    }
    bool any_found = false;
    for (const Sample& s : at) any_found = any_found || s.detection.found;
    if (!any_frame || !any_found || (last != nullptr && !Changed(*last, at, sampling.min_view_change_px))) continue;
    last = &at;
    out.view_times_ns.push_back(static_cast<int64_t>(std::llround(k * sampling.interval_s * 1e9)));
    for (std::size_t c = 0; c < videos.size(); ++c) {
      out.cameras[c].views.push_back(at[c].detection);
      out.cameras[c].has_frame.push_back(at[c].frame >= 0);
    }
  }
  return out;
}

}  // namespace lightcap::import
