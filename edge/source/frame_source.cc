// FrameSource's shared parts: exposure requests, BGR conversion, pacing, and the factory.
#include "edge/source/frame_source.h"

#include <time.h>

#include <algorithm>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "edge/source/sources.h"

namespace lightcap::edge {

const char* SourceKindName(SourceKind kind) {
  switch (kind) {
    case SourceKind::kLibcamera:
      return "libcamera";
    case SourceKind::kV4l2:
      return "v4l2";
    case SourceKind::kFiles:
      return "files";
    case SourceKind::kSynthetic:
      return "synthetic";
    case SourceKind::kPattern:
      return "pattern";
  }
  return "unknown";
}

bool FrameSource::SetExposure(const ExposureRequest& request, std::string*) {
  std::lock_guard<std::mutex> lock(exposure_mutex_);
  pending_exposure_ = request;
  current_exposure_ = request;
  return true;
}

std::optional<ExposureRequest> FrameSource::TakePendingExposure() {
  std::lock_guard<std::mutex> lock(exposure_mutex_);
  std::optional<ExposureRequest> out = pending_exposure_;
  pending_exposure_.reset();
  return out;
}

ExposureRequest FrameSource::CurrentExposure() {
  std::lock_guard<std::mutex> lock(exposure_mutex_);
  return current_exposure_;
}

bool HasSyntheticSource() {
#ifdef LIGHTCAP_EDGE_SYNTHETIC
  return true;
#else
  return false;
#endif
}

std::unique_ptr<FrameSource> OpenFrameSource(const SourceConfig& config, std::string* why) {
  switch (config.kind) {
    case SourceKind::kLibcamera:
      return MakeLibcameraSource(config);
    case SourceKind::kV4l2:
      return MakeV4l2Source(config);
    case SourceKind::kFiles:
      return MakeReplaySource(config);
    case SourceKind::kPattern:
      return MakePatternSource(config);
    case SourceKind::kSynthetic:
#ifdef LIGHTCAP_EDGE_SYNTHETIC
      return config.level == SourceLevel::kFeatures ? MakeSyntheticFeaturesSource(config, why)
                                                    : MakeSyntheticSource(config, why);
#else
      *why = "source kind 'synthetic' is not in this build (it needs LIGHTCAP_BUILD_SIM=ON, a native build)";
      return nullptr;
#endif
  }
  *why = "unknown source kind";
  return nullptr;
}

bool BgrToFrame(const uint8_t* bgr, int width, int height, size_t stride, PixelFormat format, Frame* frame,
                std::string* why) {
  if (format != PixelFormat::kBgr && (width % 2 != 0 || height % 2 != 0)) {
    *why = "frame size " + std::to_string(width) + "x" + std::to_string(height) + " is odd; " +
           PixelFormatName(format) + " needs even sizes";
    return false;
  }
  const cv::Mat src(height, width, CV_8UC3, const_cast<uint8_t*>(bgr), stride);
  frame->AllocatePacked(format, width, height);
  if (format == PixelFormat::kBgr) {
    cv::Mat dst(height, width, CV_8UC3, frame->storage.data());
    src.copyTo(dst);
    return true;
  }
  cv::Mat i420;
  cv::cvtColor(src, i420, cv::COLOR_BGR2YUV_I420);
  const size_t luma = static_cast<size_t>(width) * static_cast<size_t>(height);
  if (format == PixelFormat::kI420) {
    std::memcpy(frame->storage.data(), i420.data, luma + luma / 2);
    return true;
  }
  std::memcpy(frame->storage.data(), i420.data, luma);
  const uint8_t* u = i420.data + luma;
  const uint8_t* v = u + luma / 4;
  uint8_t* uv = frame->storage.data() + luma;
  for (size_t i = 0; i < luma / 4; ++i) {
    uv[2 * i] = u[i];
    uv[2 * i + 1] = v[i];
  }
  return true;
}

int64_t MonotonicNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
}

bool PaceFrame(double fps, int timeout_ms, int64_t* next_due_ns) {
  const int64_t now = MonotonicNowNs();
  if (fps <= 0.0) return true;
  const int64_t period = static_cast<int64_t>(1e9 / fps);
  if (*next_due_ns == 0) *next_due_ns = now;
  const int64_t wait = *next_due_ns - now;
  if (wait > int64_t{timeout_ms} * 1000000) return false;
  if (wait > 0) {
    timespec ts{static_cast<time_t>(wait / 1000000000), static_cast<long>(wait % 1000000000)};
    nanosleep(&ts, nullptr);
  }
  // A late frame does not make the next ones come faster: the schedule restarts from now when behind.
  *next_due_ns = std::max(*next_due_ns + period, MonotonicNowNs());
  return true;
}

}  // namespace lightcap::edge
