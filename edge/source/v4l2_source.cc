// The V4L2 source: a video device through OpenCV's VideoCapture (CAP_V4L2), converted to the configured format.
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <opencv2/videoio.hpp>

#include "common/wire/envelope.h"
#include "edge/source/sources.h"

namespace lightcap::edge {
namespace {

class V4l2Source final : public FrameSource {
 public:
  explicit V4l2Source(const SourceConfig& config) : config_(config) {}

  bool Start(std::string* why) override {
    struct stat st {};
    if (stat(config_.device.c_str(), &st) != 0) {
      *why = "v4l2 source: " + config_.device + ": " + std::strerror(errno) + " (no such video device here)";
      return false;
    }
    if (!S_ISCHR(st.st_mode)) {
      *why = "v4l2 source: " + config_.device + ": not a character device";
      return false;
    }
    if (!capture_.open(config_.device, cv::CAP_V4L2) || !capture_.isOpened()) {
      *why = "v4l2 source: " + config_.device + ": OpenCV's V4L2 backend cannot open it (permissions? busy?)";
      return false;
    }
    capture_.set(cv::CAP_PROP_FRAME_WIDTH, config_.width);
    capture_.set(cv::CAP_PROP_FRAME_HEIGHT, config_.height);
    if (config_.fps > 0) capture_.set(cv::CAP_PROP_FPS, config_.fps);
    width_ = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_WIDTH));
    height_ = static_cast<int>(capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
    return true;
  }

  SourceStatus Next(Frame* frame, int, std::string* why) override {
    if (std::optional<ExposureRequest> request = TakePendingExposure()) Apply(*request);
    cv::Mat image;
    // VideoCapture::read blocks for one frame period at most on a streaming device.
    if (!capture_.read(image) || image.empty()) {
      *why = "v4l2 source: " + config_.device + ": the device stopped delivering frames";
      return SourceStatus::kError;
    }
    const int64_t now_ns = wire::RealtimeNowNs();
    if (!BgrToFrame(image.data, image.cols, image.rows, image.step, config_.pixel_format, config_.yuv_matrix, frame, why)) {
      return SourceStatus::kError;
    }
    frame->frame_index = index_++;
    frame->capture_timestamp_ns = now_ns;
    // CAP_PROP_EXPOSURE is in driver units (V4L2 exposure_absolute: 100 µs).
    const double exposure = capture_.get(cv::CAP_PROP_EXPOSURE);
    frame->exposure_us = exposure > 0 ? exposure * 100.0 : 0.0;
    const double gain = capture_.get(cv::CAP_PROP_GAIN);
    frame->analogue_gain = gain > 0 ? gain : 0.0;
    return SourceStatus::kFrame;
  }

  bool SetExposure(const ExposureRequest& request, std::string* why) override {
    return FrameSource::SetExposure(request, why);
  }

  void Stop() override { capture_.release(); }

  SourceInfo info() const override { return {"v4l2", config_.device, width_, height_, config_.fps}; }

 private:
  void Apply(const ExposureRequest& request) {
    // V4L2 through OpenCV: auto exposure 3 = aperture priority (auto), 1 = manual.
    capture_.set(cv::CAP_PROP_AUTO_EXPOSURE, request.auto_exposure ? 3 : 1);
    if (!request.auto_exposure) {
      capture_.set(cv::CAP_PROP_EXPOSURE, request.exposure_us / 100.0);
      if (request.analogue_gain > 0) capture_.set(cv::CAP_PROP_GAIN, request.analogue_gain);
    }
  }

  SourceConfig config_;
  cv::VideoCapture capture_;
  uint64_t index_ = 0;
  int width_ = 0, height_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> MakeV4l2Source(const SourceConfig& config) { return std::make_unique<V4l2Source>(config); }

}  // namespace lightcap::edge
