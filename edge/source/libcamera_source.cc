// libcamera: camera discovery and the capture source (NV12 VideoRecording stream, sensor timestamps, exposure).
//
// Built against Debian 12's libcamera 0.0.3 (ControlList::get returns std::optional). Timestamps: libcamera's
// SensorTimestamp is the V4L2 buffer timestamp of the frame's start of exposure, on CLOCK_MONOTONIC (the V4L2
// default; CLOCK_BOOTTIME differs only across a suspend, which a unit never does). It is mapped to
// CLOCK_REALTIME by an offset realtime − monotonic measured at every completion from the tightest of three
// bracketed clock reads (docs/edge.md "Timestamps"), so a chrony/PTP step shows up at the next frame.
#include "edge/source/libcamera_source.h"

#include <sys/mman.h>
#include <time.h>

#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>
#include <libcamera/color_space.h>
#include <libcamera/control_ids.h>
#include <libcamera/formats.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/property_ids.h>
#include <libcamera/request.h>
#include <libcamera/stream.h>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <mutex>

#include "common/wire/envelope.h"
#include "edge/source/sources.h"

namespace lightcap::edge {

LibcameraProbe ProbeLibcamera() {
  LibcameraProbe probe;
  probe.libcamera_version = libcamera::CameraManager::version();
  auto manager = std::make_unique<libcamera::CameraManager>();
  const int ret = manager->start();
  if (ret < 0) {
    probe.start_error = ret;
    return probe;
  }
  probe.manager_started = true;
  for (const std::shared_ptr<libcamera::Camera>& camera : manager->cameras()) {
    LibcameraCameraInfo info;
    info.id = camera->id();
    if (auto model = camera->properties().get(libcamera::properties::Model)) info.model = *model;
    probe.cameras.push_back(std::move(info));
  }
  manager->stop();
  return probe;
}

std::string DescribeLibcameraProbe(const LibcameraProbe& probe) {
  std::string text = "libcamera " + probe.libcamera_version + ": ";
  if (!probe.manager_started) {
    return text + "camera manager failed to start (error " + std::to_string(probe.start_error) + ")";
  }
  text += std::to_string(probe.cameras.size()) + (probe.cameras.size() == 1 ? " camera" : " cameras");
  if (probe.cameras.empty()) return text + " (no camera connected, or the unit lacks access to /dev/media*)";
  for (const LibcameraCameraInfo& c : probe.cameras) {
    text += "; " + c.id + (c.model.empty() ? "" : " (" + c.model + ")");
  }
  return text;
}

namespace {

int64_t ClockNs(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return int64_t{ts.tv_sec} * 1000000000 + ts.tv_nsec;
}

// CLOCK_REALTIME − CLOCK_MONOTONIC (ns): the monotonic read bracketed by two realtime reads, tightest of three.
int64_t RealtimeMinusMonotonicNs() {
  int64_t best_offset = 0, best_width = INT64_MAX;
  for (int i = 0; i < 3; ++i) {
    const int64_t r0 = ClockNs(CLOCK_REALTIME);
    const int64_t m = ClockNs(CLOCK_MONOTONIC);
    const int64_t r1 = ClockNs(CLOCK_REALTIME);
    if (r1 - r0 < best_width) {
      best_width = r1 - r0;
      best_offset = r0 + (r1 - r0) / 2 - m;
    }
  }
  return best_offset;
}

// One mmap'ed dmabuf (several planes may share one fd).
struct Mapping {
  void* address = MAP_FAILED;
  size_t length = 0;
};

class LibcameraSource final : public FrameSource {
 public:
  explicit LibcameraSource(const SourceConfig& config) : config_(config) {}
  ~LibcameraSource() override { Stop(); }

  bool Start(std::string* why) override {
    manager_ = std::make_unique<libcamera::CameraManager>();
    if (const int ret = manager_->start(); ret < 0) {
      *why = "libcamera: camera manager failed to start (error " + std::to_string(ret) + ")";
      return false;
    }
    manager_started_ = true;
    if (manager_->cameras().empty()) {
      *why = "libcamera " + libcamera::CameraManager::version() +
             ": no camera found (no camera connected, or no access to /dev/media*); try lightcap-edge "
             "--list-cameras";
      return false;
    }
    camera_ = config_.camera.empty() ? manager_->cameras().front() : manager_->get(config_.camera);
    if (!camera_) {
      *why = "libcamera: no camera with id '" + config_.camera + "' (lightcap-edge --list-cameras lists them)";
      return false;
    }
    if (camera_->acquire() < 0) {
      *why = "libcamera: camera '" + camera_->id() + "' is in use by another process";
      camera_.reset();
      return false;
    }
    acquired_ = true;
    detail_ = camera_->id();
    if (auto model = camera_->properties().get(libcamera::properties::Model)) detail_ += " (" + *model + ")";

    configuration_ = camera_->generateConfiguration({libcamera::StreamRole::VideoRecording});
    if (!configuration_ || configuration_->empty()) {
      *why = "libcamera: camera '" + camera_->id() + "' offers no VideoRecording stream";
      return false;
    }
    libcamera::StreamConfiguration& stream_config = configuration_->at(0);
    stream_config.pixelFormat = libcamera::formats::NV12;
    stream_config.size = libcamera::Size(static_cast<unsigned>(config_.width), static_cast<unsigned>(config_.height));
    stream_config.bufferCount = 4;
    // BT.601 limited range: the marker detector's default YuvMatrix (edge.yaml detector.yuv_matrix must match
    // what the camera actually delivers; the hello's source detail names it).
    stream_config.colorSpace = libcamera::ColorSpace::Smpte170m;
    const libcamera::CameraConfiguration::Status status = configuration_->validate();
    if (status == libcamera::CameraConfiguration::Invalid) {
      *why = "libcamera: camera '" + camera_->id() + "' rejects an NV12 stream of " + std::to_string(config_.width) +
             "x" + std::to_string(config_.height);
      return false;
    }
    if (stream_config.pixelFormat != libcamera::formats::NV12) {
      *why = "libcamera: camera '" + camera_->id() + "' cannot deliver NV12 (offers " +
             stream_config.pixelFormat.toString() + ")";
      return false;
    }
    if (camera_->configure(configuration_.get()) < 0) {
      *why = "libcamera: configuring camera '" + camera_->id() + "' failed";
      return false;
    }
    stream_ = stream_config.stream();
    detail_ += ", " + libcamera::ColorSpace::toString(stream_config.colorSpace);
    width_ = static_cast<int>(stream_config.size.width);
    height_ = static_cast<int>(stream_config.size.height);
    stride_ = static_cast<int>(stream_config.stride);

    allocator_ = std::make_unique<libcamera::FrameBufferAllocator>(camera_);
    if (allocator_->allocate(stream_) < 0) {
      *why = "libcamera: cannot allocate frame buffers for camera '" + camera_->id() + "'";
      return false;
    }
    for (const std::unique_ptr<libcamera::FrameBuffer>& buffer : allocator_->buffers(stream_)) {
      if (!MapBuffer(buffer.get(), why)) return false;
      std::unique_ptr<libcamera::Request> request = camera_->createRequest(requests_.size());
      if (!request || request->addBuffer(stream_, buffer.get()) < 0) {
        *why = "libcamera: cannot create a capture request for camera '" + camera_->id() + "'";
        return false;
      }
      requests_.push_back(std::move(request));
    }
    camera_->requestCompleted.connect(this, &LibcameraSource::OnRequestCompleted);
    libcamera::ControlList start_controls(camera_->controls());
    if (config_.fps > 0) {
      const auto frame_us = static_cast<int64_t>(1e6 / config_.fps);
      start_controls.set(libcamera::controls::FrameDurationLimits, {frame_us, frame_us});
    }
    if (camera_->start(&start_controls) < 0) {
      *why = "libcamera: starting camera '" + camera_->id() + "' failed";
      return false;
    }
    started_ = true;
    for (std::unique_ptr<libcamera::Request>& request : requests_) {
      if (camera_->queueRequest(request.get()) < 0) {
        *why = "libcamera: queueing a request on camera '" + camera_->id() + "' failed";
        return false;
      }
    }
    return true;
  }

  SourceStatus Next(Frame* frame, int timeout_ms, std::string* why) override {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!ready_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [this] { return !frames_.empty() || failed_; })) {
      return SourceStatus::kTimeout;
    }
    if (frames_.empty()) {
      *why = "libcamera: camera '" + detail_ + "' reported a failed request";
      return SourceStatus::kError;
    }
    *frame = std::move(frames_.front());
    frames_.pop_front();
    return SourceStatus::kFrame;
  }

  void Stop() override {
    if (started_) camera_->stop();
    started_ = false;
    if (camera_) camera_->requestCompleted.disconnect(this);
    requests_.clear();
    for (auto& [fd, mapping] : mappings_) {
      if (mapping.address != MAP_FAILED) munmap(mapping.address, mapping.length);
    }
    mappings_.clear();
    if (allocator_ && stream_ != nullptr) allocator_->free(stream_);
    allocator_.reset();
    if (acquired_) camera_->release();
    acquired_ = false;
    camera_.reset();
    if (manager_started_) manager_->stop();
    manager_started_ = false;
  }

  SourceInfo info() const override { return {"libcamera", detail_, width_, height_, config_.fps}; }

  uint64_t dropped_frames() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }

 private:
  static constexpr size_t kMaxQueuedFrames = 2;

  bool MapBuffer(const libcamera::FrameBuffer* buffer, std::string* why) {
    for (const libcamera::FrameBuffer::Plane& plane : buffer->planes()) {
      const int fd = plane.fd.get();
      Mapping& mapping = mappings_[fd];
      const size_t end = size_t{plane.offset} + plane.length;
      if (mapping.address != MAP_FAILED && mapping.length >= end) continue;
      if (mapping.address != MAP_FAILED) munmap(mapping.address, mapping.length);
      mapping.length = std::max(mapping.length, end);
      mapping.address = mmap(nullptr, mapping.length, PROT_READ, MAP_SHARED, fd, 0);
      if (mapping.address == MAP_FAILED) {
        *why = "libcamera: cannot mmap a frame buffer (" + std::string(std::strerror(errno)) + ")";
        return false;
      }
    }
    return true;
  }

  // On libcamera's thread: copy the NV12 planes out, read the metadata, hand the frame over, re-queue at once.
  void OnRequestCompleted(libcamera::Request* request) {
    if (request->status() == libcamera::Request::RequestCancelled) return;
    const int64_t offset_ns = RealtimeMinusMonotonicNs();
    const libcamera::FrameBuffer* buffer = request->buffers().begin()->second;
    Frame frame;
    frame.AllocatePacked(PixelFormat::kNv12, width_, height_);
    const std::vector<libcamera::FrameBuffer::Plane>& planes = buffer->planes();
    // NV12 comes as one plane (Y then CbCr at stride·height) or two; rows are stride_ bytes apart.
    const uint8_t* y = PlaneAddress(planes[0]);
    const uint8_t* uv = planes.size() > 1 ? PlaneAddress(planes[1]) : y + size_t(stride_) * size_t(height_);
    for (int row = 0; row < height_; ++row) {
      std::memcpy(frame.storage.data() + size_t(row) * size_t(width_), y + size_t(row) * size_t(stride_),
                  size_t(width_));
    }
    uint8_t* uv_out = frame.storage.data() + frame.plane_offset[1];
    for (int row = 0; row < height_ / 2; ++row) {
      std::memcpy(uv_out + size_t(row) * size_t(width_), uv + size_t(row) * size_t(stride_), size_t(width_));
    }
    const libcamera::ControlList& metadata = request->metadata();
    const uint32_t sequence = buffer->metadata().sequence;
    if (!first_sequence_) first_sequence_ = sequence;
    frame.chroma_siting = config_.chroma_siting;
    frame.frame_index = sequence - *first_sequence_;
    const std::optional<int64_t> sensor_ns = metadata.get(libcamera::controls::SensorTimestamp);
    frame.capture_timestamp_ns =
        sensor_ns ? *sensor_ns + offset_ns : static_cast<int64_t>(buffer->metadata().timestamp) + offset_ns;
    if (auto exposure = metadata.get(libcamera::controls::ExposureTime)) frame.exposure_us = *exposure;
    if (auto gain = metadata.get(libcamera::controls::AnalogueGain)) frame.analogue_gain = *gain;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (request->status() != libcamera::Request::RequestComplete) {
        ++dropped_;
      } else {
        if (frames_.size() >= kMaxQueuedFrames) {
          frames_.pop_front();
          ++dropped_;
        }
        frames_.push_back(std::move(frame));
      }
    }
    ready_.notify_one();
    request->reuse(libcamera::Request::ReuseBuffers);
    if (std::optional<ExposureRequest> exposure = TakePendingExposure()) {
      libcamera::ControlList& controls = request->controls();
      controls.set(libcamera::controls::AeEnable, exposure->auto_exposure);
      if (!exposure->auto_exposure) {
        controls.set(libcamera::controls::ExposureTime, static_cast<int32_t>(exposure->exposure_us));
        if (exposure->analogue_gain > 0) {
          controls.set(libcamera::controls::AnalogueGain, static_cast<float>(exposure->analogue_gain));
        }
      }
    }
    if (camera_->queueRequest(request) < 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      failed_ = true;
      ready_.notify_one();
    }
  }

  const uint8_t* PlaneAddress(const libcamera::FrameBuffer::Plane& plane) const {
    const Mapping& mapping = mappings_.at(plane.fd.get());
    return static_cast<const uint8_t*>(mapping.address) + plane.offset;
  }

  SourceConfig config_;
  std::unique_ptr<libcamera::CameraManager> manager_;
  std::shared_ptr<libcamera::Camera> camera_;
  std::unique_ptr<libcamera::CameraConfiguration> configuration_;
  std::unique_ptr<libcamera::FrameBufferAllocator> allocator_;
  libcamera::Stream* stream_ = nullptr;
  std::vector<std::unique_ptr<libcamera::Request>> requests_;
  std::map<int, Mapping> mappings_;
  bool manager_started_ = false, acquired_ = false, started_ = false;
  std::string detail_;
  int width_ = 0, height_ = 0, stride_ = 0;
  std::optional<uint32_t> first_sequence_;

  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Frame> frames_;
  uint64_t dropped_ = 0;
  bool failed_ = false;
};

}  // namespace

std::unique_ptr<FrameSource> MakeLibcameraSource(const SourceConfig& config) {
  return std::make_unique<LibcameraSource>(config);
}

}  // namespace lightcap::edge
