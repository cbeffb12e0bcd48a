// FrameSource's shared parts: exposure requests, BGR conversion (the project's one YUV kernel), pacing, the factory.
#include "edge/source/frame_source.h"

#include <time.h>

#include <algorithm>
#include <cstring>

#include "edge/source/source_registry.h"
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
      break;  // not the edge's own: registered by the simulator's library, if linked (source_registry.h)
  }
  if (FrameSourceFactory factory = RegisteredFrameSource(config.kind)) return factory(config, why);
  *why = UnavailableSourceKindMessage(config.kind);
  return nullptr;
}

bool BgrToFrame(const uint8_t* bgr, int width, int height, size_t stride, PixelFormat format, YuvMatrix matrix,
                Frame* frame, std::string* why) {
  if (format != PixelFormat::kBgr && (width % 2 != 0 || height % 2 != 0)) {
    *why = "frame size " + std::to_string(width) + "x" + std::to_string(height) + " is odd; " +
           PixelFormatName(format) + " needs even sizes";
    return false;
  }
  frame->AllocatePacked(format, width, height);
  frame->chroma_siting = ChromaSiting::kCentre;
  uint8_t* out = frame->storage.data();
  if (format == PixelFormat::kBgr) {
    const size_t row = 3 * static_cast<size_t>(width);
    for (int j = 0; j < height; ++j) std::memcpy(out + row * j, bgr + stride * j, row);
    return true;
  }
  const size_t w = static_cast<size_t>(width), luma = w * static_cast<size_t>(height);
  if (format == PixelFormat::kI420) {
    BgrToYuv420(bgr, stride, width, height, matrix, out, w, out + luma, out + luma + luma / 4, w / 2, 1);
  } else {
    BgrToYuv420(bgr, stride, width, height, matrix, out, w, out + luma, out + luma + 1, w, 2);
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
