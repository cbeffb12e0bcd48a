// A captured frame and the FrameProcessor interface that turns one into a v1::FeatureFrame (docs/edge.md).
//
// The unit's pipeline (edge/daemon/unit.h) hands every frame it does not drop to one FrameProcessor, on the
// processing thread. The marker/pattern detector (edge/detect/) implements FrameProcessor; FrameInfoProcessor
// below is the one that runs where no detector is wired: it reports the frame's index, size, exposure and gain.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/image/yuv.h"
#include "proto/lightcap/v1/wire.pb.h"

namespace lightcap::edge {

enum class PixelFormat {
  kNv12,  // plane 0 Y (width × height), plane 1 interleaved Cb,Cr (width/2 pairs × height/2 rows)
  kI420,  // plane 0 Y, plane 1 Cb, plane 2 Cr (width/2 × height/2 each)
  kBgr,   // plane 0 packed B,G,R bytes (3·width × height)
};
const char* PixelFormatName(PixelFormat format);  // "nv12", "i420", "bgr"

// One plane of a frame: rows of `row_bytes` useful bytes, `stride` bytes apart (stride >= row_bytes).
struct FramePlane {
  const uint8_t* data = nullptr;
  int stride = 0;
  int row_bytes = 0;
  int rows = 0;
};

// A frame owns its pixels (sources copy out of their capture buffers, so a frame outlives the buffer's reuse).
// Invariants: width, height > 0 and even for the 4:2:0 formats; planes()[i] lie inside storage.
struct Frame {
  PixelFormat format = PixelFormat::kNv12;
  int width = 0;
  int height = 0;
  uint64_t frame_index = 0;          // index at the source, from 0; gaps = frames the source skipped
  int64_t capture_timestamp_ns = 0;  // CLOCK_REALTIME ns since the Unix epoch (DESIGN §3)
  double exposure_us = 0.0;          // 0 = unknown
  double analogue_gain = 0.0;        // 0 = unknown
  std::vector<uint8_t> storage;      // the pixels, planes at plane_offset with plane_stride
  std::array<size_t, 3> plane_offset{};
  std::array<int, 3> plane_stride{};
  // Where the 4:2:0 chroma samples sit (common/image/yuv.h); the marker detector places them there.
  ChromaSiting chroma_siting = ChromaSiting::kCentre;
  // A features-level source (synthetic, level features) hands out ready features instead of pixels: then storage
  // is empty, width/height/frame_index/exposure describe the frame the features came from, and the pipeline's
  // processor is the pass-through ReadyFeaturesProcessor (edge/daemon/ready_features_processor.h).
  std::optional<v1::FeatureFrame> features;

  int num_planes() const { return format == PixelFormat::kI420 ? 3 : format == PixelFormat::kNv12 ? 2 : 1; }
  FramePlane plane(int i) const;
  // Allocates storage for a tightly packed frame of this format and size (strides = row bytes).
  void AllocatePacked(PixelFormat pixel_format, int frame_width, int frame_height);
};

// What the host asked the processor to do (Command SetMode / SetThresholds), read once per frame.
struct ProcessorSettings {
  v1::Mode mode = v1::MODE_TRACKING;
  uint32_t pattern_every_nth_frame = 1;  // calibration mode: the pattern detector on every Nth frame
  bool thresholds_given = false;         // true once the host sent SetThresholds; the values below are then its
  double min_marker_area_px = 0.0;
  double max_marker_area_px = 0.0;
  double min_marker_quality = 0.0;
};

// Turns a frame into features. Called on one thread (the processing thread); never throws. The pipeline calls it
// only in calibration and tracking mode, and sets FeatureFrame.detect_time_ms itself (the time Process took).
class FrameProcessor {
 public:
  virtual ~FrameProcessor() = default;
  // Fills *out (cleared by the caller) for `frame`: FillFrameInfo(frame, out) plus whatever it detects.
  // False with *why (one line) when the frame cannot be processed (e.g. an unsupported pixel format); the
  // pipeline counts and skips such frames.
  [[nodiscard]] virtual bool Process(const Frame& frame, const ProcessorSettings& settings, v1::FeatureFrame* out,
                                     std::string* why) = 0;
  virtual const char* name() const = 0;
};

// frame_index, image_size, exposure_us and analogue_gain of `frame` into *out.
void FillFrameInfo(const Frame& frame, v1::FeatureFrame* out);

// The processor without a detector: FillFrameInfo only (edge.yaml `processor: frame_info`).
class FrameInfoProcessor final : public FrameProcessor {
 public:
  bool Process(const Frame& frame, const ProcessorSettings& settings, v1::FeatureFrame* out, std::string* why) override;
  const char* name() const override { return "frame_info"; }
};

}  // namespace lightcap::edge
