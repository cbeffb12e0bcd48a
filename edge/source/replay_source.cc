// The replay source: a sorted folder of PNG/JPEG images, a YUV4MPEG2 file or a video file, paced at fps or as fast
// as possible.
#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>
#include <vector>

#include "common/wire/envelope.h"
#include "edge/source/sources.h"
#include "edge/source/y4m_reader.h"

namespace lightcap::edge {
namespace {

bool IsImageFile(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

class ReplaySource final : public FrameSource {
 public:
  explicit ReplaySource(const SourceConfig& config) : config_(config) {}

  bool Start(std::string* why) override {
    std::error_code ec;
    const std::filesystem::path path(config_.path);
    if (std::filesystem::is_directory(path, ec)) {
      for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
        if (entry.is_regular_file() && IsImageFile(entry.path())) files_.push_back(entry.path());
      }
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) {
        *why = "files source: " + config_.path + ": no .png/.jpg/.jpeg images in the folder";
        return false;
      }
      cv::Mat first = cv::imread(files_.front().string(), cv::IMREAD_COLOR);
      if (first.empty()) {
        *why = "files source: " + files_.front().string() + ": not a readable image";
        return false;
      }
      width_ = first.cols;
      height_ = first.rows;
      return true;
    }
    if (!std::filesystem::is_regular_file(path, ec)) {
      *why = "files source: " + config_.path + ": no such folder or video file";
      return false;
    }
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".y4m") {
      if (config_.pixel_format == PixelFormat::kBgr) {
        *why = "files source: " + config_.path + ": a .y4m file holds 4:2:0 Y'CbCr; pixel_format must be nv12 or i420";
        return false;
      }
      y4m_ = std::make_unique<Y4mReader>();
      if (!y4m_->Open(config_.path, why)) return false;
      width_ = y4m_->width();
      height_ = y4m_->height();
      return true;
    }
    if (!video_.open(config_.path) || !video_.isOpened()) {
      *why = "files source: " + config_.path + ": OpenCV cannot open it as a video";
      return false;
    }
    width_ = static_cast<int>(video_.get(cv::CAP_PROP_FRAME_WIDTH));
    height_ = static_cast<int>(video_.get(cv::CAP_PROP_FRAME_HEIGHT));
    return true;
  }

  SourceStatus Next(Frame* frame, int timeout_ms, std::string* why) override {
    if (config_.frame_limit != 0 && delivered_ >= config_.frame_limit) return SourceStatus::kEnd;
    if (!PaceFrame(config_.fps, timeout_ms, &next_due_ns_)) return SourceStatus::kTimeout;
    cv::Mat image;
    if (y4m_) {
      Y4mReader::Status status = y4m_->Read(config_.pixel_format, frame, why);
      if (status == Y4mReader::Status::kEnd && config_.loop && delivered_ > 0) {
        y4m_->Rewind();
        status = y4m_->Read(config_.pixel_format, frame, why);
      }
      if (status == Y4mReader::Status::kEnd) return SourceStatus::kEnd;
      if (status == Y4mReader::Status::kError) return SourceStatus::kError;
      Stamp(frame);
      return SourceStatus::kFrame;
    }
    if (!files_.empty()) {
      if (position_ >= files_.size()) {
        if (!config_.loop) return SourceStatus::kEnd;
        position_ = 0;
      }
      const std::filesystem::path& file = files_[position_++];
      image = cv::imread(file.string(), cv::IMREAD_COLOR);
      if (image.empty()) {
        *why = "files source: " + file.string() + ": not a readable image";
        return SourceStatus::kError;
      }
      if (image.cols != width_ || image.rows != height_) {
        *why = "files source: " + file.string() + ": size " + std::to_string(image.cols) + "x" +
               std::to_string(image.rows) + " differs from the first image's " + std::to_string(width_) + "x" +
               std::to_string(height_);
        return SourceStatus::kError;
      }
    } else if (!video_.read(image) || image.empty()) {
      if (!config_.loop || delivered_ == 0) return SourceStatus::kEnd;
      video_.set(cv::CAP_PROP_POS_FRAMES, 0);
      if (!video_.read(image) || image.empty()) return SourceStatus::kEnd;
    }
    if (!BgrToFrame(image.data, image.cols, image.rows, image.step, config_.pixel_format, config_.yuv_matrix, frame, why)) {
      *why = "files source: " + config_.path + ": " + *why;
      return SourceStatus::kError;
    }
    Stamp(frame);
    return SourceStatus::kFrame;
  }

  void Stop() override { video_.release(); }

  SourceInfo info() const override { return {"files", config_.path, width_, height_, config_.fps}; }
  bool live() const override { return config_.fps > 0.0; }

 private:
  void Stamp(Frame* frame) {
    const ExposureRequest exposure = CurrentExposure();
    frame->frame_index = delivered_++;
    frame->capture_timestamp_ns = wire::RealtimeNowNs();
    frame->exposure_us = exposure.auto_exposure ? 0.0 : exposure.exposure_us;
    frame->analogue_gain = exposure.auto_exposure ? 0.0 : exposure.analogue_gain;
  }

  SourceConfig config_;
  std::unique_ptr<Y4mReader> y4m_;
  std::vector<std::filesystem::path> files_;
  cv::VideoCapture video_;
  size_t position_ = 0;
  uint64_t delivered_ = 0;
  int width_ = 0, height_ = 0;
  int64_t next_due_ns_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> MakeReplaySource(const SourceConfig& config) {
  return std::make_unique<ReplaySource>(config);
}

}  // namespace lightcap::edge
