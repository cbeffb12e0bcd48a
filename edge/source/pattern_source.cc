// The in-memory test-pattern source: a bright disc moving over a grey gradient, rendered per frame (no files).
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "common/wire/envelope.h"
#include "edge/source/sources.h"

namespace lightcap::edge {
namespace {

class PatternSource final : public FrameSource {
 public:
  explicit PatternSource(const SourceConfig& config) : config_(config) {}

  bool Start(std::string* why) override {
    if (config_.width < 16 || config_.height < 16 || config_.width % 2 != 0 || config_.height % 2 != 0) {
      *why = "pattern source: width and height must be even and >= 16";
      return false;
    }
    cv::Mat background(config_.height, config_.width, CV_8UC3);
    for (int y = 0; y < config_.height; ++y) {
      const auto level = static_cast<uint8_t>(40 + (120 * y) / config_.height);
      background.row(y).setTo(cv::Scalar(level, level, level));
    }
    background_ = background;
    return true;
  }

  SourceStatus Next(Frame* frame, int timeout_ms, std::string* why) override {
    if (config_.frame_limit != 0 && index_ >= config_.frame_limit) return SourceStatus::kEnd;
    if (!PaceFrame(config_.fps, timeout_ms, &next_due_ns_)) return SourceStatus::kTimeout;
    cv::Mat image = background_.clone();
    const double phase = 2.0 * std::numbers::pi * static_cast<double>(index_ % 120) / 120.0;
    const cv::Point centre(static_cast<int>(config_.width * (0.5 + 0.3 * std::cos(phase))),
                           static_cast<int>(config_.height * (0.5 + 0.3 * std::sin(phase))));
    cv::circle(image, centre, std::max(4, config_.height / 20), cv::Scalar(30, 40, 220), cv::FILLED, cv::LINE_AA);
    if (!BgrToFrame(image.data, image.cols, image.rows, image.step, config_.pixel_format, config_.yuv_matrix, frame, why)) {
      return SourceStatus::kError;
    }
    const ExposureRequest exposure = CurrentExposure();
    frame->frame_index = index_++;
    frame->capture_timestamp_ns = wire::RealtimeNowNs();
    frame->exposure_us = exposure.auto_exposure ? 10000.0 : exposure.exposure_us;
    frame->analogue_gain = exposure.auto_exposure || exposure.analogue_gain == 0.0 ? 1.0 : exposure.analogue_gain;
    return SourceStatus::kFrame;
  }

  void Stop() override {}

  SourceInfo info() const override {
    return {"pattern", "in-memory test pattern", config_.width, config_.height, config_.fps};
  }

 private:
  SourceConfig config_;
  cv::Mat background_;
  uint64_t index_ = 0;
  int64_t next_due_ns_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> MakePatternSource(const SourceConfig& config) {
  return std::make_unique<PatternSource>(config);
}

}  // namespace lightcap::edge
