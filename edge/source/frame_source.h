// The frame-source interface of the edge (libcamera's frame-generator idea): one way to get frames, whatever
// delivers them — the camera through libcamera, a V4L2 device through OpenCV, a replayed folder/video, an in-memory
// test pattern, or (registered from outside edge/, source_registry.h) a rendered simulator scenario.
// docs/edge.md "Frame sources".
//
//   std::string why;
//   std::unique_ptr<FrameSource> source = OpenFrameSource(config, &why);   // nullptr + why on failure
//   if (!source || !source->Start(&why)) { ...one-line error... }
//   Frame frame;
//   while (source->Next(&frame, 100, &why) != SourceStatus::kEnd) { ... }
//   source->Stop();
//
// No exceptions cross this interface (STYLE, edge): failures are a status plus a one-line reason.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "common/image/yuv.h"
#include "edge/source/frame.h"

namespace lightcap::edge {

enum class SourceKind { kLibcamera, kV4l2, kFiles, kSynthetic, kPattern };
const char* SourceKindName(SourceKind kind);  // "libcamera", "v4l2", "files", "synthetic", "pattern"

// synthetic: what the source hands out. kImages: rendered frames for a detector; kFeatures: the simulator's own
// FeatureFrames (Frame::features, no pixels), paced on the scenario's timeline (docs/edge.md "Frame sources").
enum class SourceLevel { kImages, kFeatures };

// edge.yaml `source:` (docs/edge.md); which fields apply depends on kind.
struct SourceConfig {
  SourceKind kind = SourceKind::kLibcamera;
  std::string camera;    // libcamera: camera id ("" = the first camera); synthetic: scenario camera id
  std::string device;    // v4l2: device path, e.g. /dev/video0
  std::string path;      // files: an image folder (sorted *.png/*.jpg/*.jpeg) or a video file
  std::string scenario;  // synthetic: scenario file
  int width = 1920;      // libcamera, v4l2, pattern: requested size (libcamera may adjust it)
  int height = 1080;
  double fps = 30.0;         // nominal rate; files/pattern/synthetic: pacing (0 = as fast as possible)
  uint64_t frame_limit = 0;  // files/pattern/synthetic: stop after this many frames (0 = no limit)
  uint64_t start_frame = 0;  // synthetic: first scenario frame index
  bool loop = false;         // files: start again at the end
  PixelFormat pixel_format = PixelFormat::kNv12;  // files, v4l2, pattern, synthetic: delivered format
  // The Y'CbCr matrix the sources that convert BGR encode with (edge.yaml detector.yuv_matrix; BT.601 limited
  // without a detector), so that a converted frame is read back as it was written.
  YuvMatrix yuv_matrix = YuvMatrix::kBt601Limited;
  // libcamera: where the camera's ISP sites its 4:2:0 chroma (edge.yaml source.chroma_siting, docs/edge.md
  // "Chroma siting"); the other sources know theirs (converted frames: centre; y4m files: from the header).
  ChromaSiting chroma_siting = ChromaSiting::kLeft;
  SourceLevel level = SourceLevel::kImages;       // synthetic: rendered images or the simulator's features
  double speed = 1.0;          // synthetic features: the scenario timeline runs this many times faster than the wall
  int64_t time_origin_ns = 0;  // synthetic features: CLOCK_REALTIME ns when Timeline::start_ns is due (0 = at Start)
  // synthetic features, instead of time_origin_ns: a file to wait for that holds the origin (written by whoever
  // starts the scenario, e.g. lightcap demo once every unit is connected); no frame until it exists.
  std::string time_origin_file;
};

enum class SourceStatus {
  kFrame,    // *frame holds the next frame
  kTimeout,  // nothing within the timeout; call again
  kEnd,      // a finite source is exhausted (files without loop, frame_limit reached)
  kError,    // the source failed (*why); the daemon stops
};

// Exposure control (Command SetExposure): auto, or a fixed exposure time and analogue gain (0 = unchanged).
struct ExposureRequest {
  bool auto_exposure = true;
  double exposure_us = 0.0;
  double analogue_gain = 0.0;
};

struct SourceInfo {
  std::string kind;    // SourceKindName
  std::string detail;  // camera id and model, device, folder, scenario + camera
  int width = 0;       // delivered size (after Start)
  int height = 0;
  double nominal_fps = 0.0;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Opens the device/files and starts delivering. False + *why (one line naming the device/file) on failure.
  [[nodiscard]] virtual bool Start(std::string* why) = 0;
  // Waits at most timeout_ms for the next frame. Called from one thread (the capture thread).
  [[nodiscard]] virtual SourceStatus Next(Frame* frame, int timeout_ms, std::string* why) = 0;
  // Stops capture and releases the device; idempotent.
  virtual void Stop() = 0;
  virtual SourceInfo info() const = 0;
  // A live source (a camera, or any source paced at an fps) is never held up: frames the processor cannot keep up
  // with are dropped and counted. A source that is not live (a replay at fps 0, "as fast as possible") waits for the
  // processor instead, so a replay loses no frame.
  virtual bool live() const { return true; }
  // Frames the source itself lost before Next() could take them (e.g. libcamera completions while the capture
  // thread was late); thread-safe.
  virtual uint64_t dropped_frames() const { return 0; }

  // Requests an exposure change; thread-safe (the network thread calls it). Applied to frames captured from then
  // on. False + *why when the source cannot honour it (e.g. a V4L2 device without exposure control).
  [[nodiscard]] virtual bool SetExposure(const ExposureRequest& request, std::string* why);

 protected:
  // The request made by SetExposure and not yet taken by the capture thread (nullopt = none pending).
  std::optional<ExposureRequest> TakePendingExposure();
  // The request in force (what the frames report for sources without real exposure control).
  ExposureRequest CurrentExposure();

 private:
  std::mutex exposure_mutex_;
  std::optional<ExposureRequest> pending_exposure_;
  ExposureRequest current_exposure_;
};

// Creates the source a config asks for (not yet started): a built-in kind, or the factory registered for the kind
// (edge/source/source_registry.h: synthetic, the simulator's). nullptr + *why when nobody registered the kind (one
// line naming source.kind and the kinds this build has) or a parameter is unusable.
[[nodiscard]] std::unique_ptr<FrameSource> OpenFrameSource(const SourceConfig& config, std::string* why);

// --- shared by the sources ---
// Copies a BGR image (CV_8UC3 data, `stride` bytes per row) into *frame as `format`: the 4:2:0 formats with the
// project's one kernel (common/image/yuv.h BgrToYuv420: Y per pixel, each chroma sample from its 2 × 2 block's
// mean, centre siting) in `matrix`; frame->chroma_siting = kCentre. 4:2:0 formats need even sizes. False + *why
// for odd sizes with a 4:2:0 format.
[[nodiscard]] bool BgrToFrame(const uint8_t* bgr, int width, int height, size_t stride, PixelFormat format,
                              YuvMatrix matrix, Frame* frame, std::string* why);

// Sleeps until the next frame is due at `fps` (0 = no pacing); *next_due_ns holds the schedule (CLOCK_MONOTONIC).
// Returns false if the wait would exceed timeout_ms (the caller reports kTimeout and is called again).
bool PaceFrame(double fps, int timeout_ms, int64_t* next_due_ns);
int64_t MonotonicNowNs();

}  // namespace lightcap::edge
