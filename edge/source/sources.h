// The edge's built-in frame sources behind OpenFrameSource() (frame_source.h); each lives in its own .cc file.
#pragma once

#include <memory>

#include "edge/source/frame_source.h"

namespace lightcap::edge {

// libcamera_source.cc: the camera through libcamera (NV12 VideoRecording stream).
std::unique_ptr<FrameSource> MakeLibcameraSource(const SourceConfig& config);
// v4l2_source.cc: a V4L2 device through cv::VideoCapture(CAP_V4L2).
std::unique_ptr<FrameSource> MakeV4l2Source(const SourceConfig& config);
// replay_source.cc: a sorted image folder or a video file, paced at fps (0 = as fast as possible).
std::unique_ptr<FrameSource> MakeReplaySource(const SourceConfig& config);
// pattern_source.cc: an in-memory moving test pattern (a bright disc on a gradient), paced at fps.
std::unique_ptr<FrameSource> MakePatternSource(const SourceConfig& config);
// (synthetic: not here, the simulator's library registers it, edge/source/source_registry.h.)

}  // namespace lightcap::edge
