// A non-owning view of one camera frame (NV12, I420 or BGR, with row strides) and its Y'CbCr encoding.
//
// The detectors read frames through FrameView so that a libcamera buffer, a V4L2 buffer or a cv::Mat is used in
// place, without a copy. MakeFrameView checks everything the detectors rely on (even size, strides, buffer
// length) and says in one line what is wrong; the detectors never read outside a view it accepted.
//
//   FrameView frame;
//   std::string why;
//   if (!MakeFrameView(PixelFormat::kNv12, data, size, 1920, 1080, /*stride=*/2048, &frame, &why)) count(why);
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "common/image/yuv.h"
#include "edge/source/frame.h"  // PixelFormat (shared with the frame sources)

namespace lightcap::edge {

// The Y'CbCr matrices and their constants are common/image/yuv.h's (shared with the simulator).
using lightcap::ChromaSiting;
using lightcap::ChromaSitingName;
using lightcap::CoefficientsOf;
using lightcap::YuvCoefficients;
using lightcap::YuvMatrix;
using lightcap::YuvMatrixName;

// Planes of one frame. NV12: plane[0] = Y, plane[1] = CbCr pairs; I420: Y, Cb, Cr; BGR: plane[0] only.
// stride[k] is the distance in bytes between the starts of two rows of plane k (≥ its row's bytes).
// Width and height are even and > 0 for every format (4:2:0 chroma; the BGR path classifies 2 × 2 blocks too).
struct FrameView {
  PixelFormat format = PixelFormat::kNv12;
  int width = 0;
  int height = 0;
  const uint8_t* plane[3] = {nullptr, nullptr, nullptr};
  std::size_t stride[3] = {0, 0, 0};
  // Where the 4:2:0 chroma samples sit (common/image/yuv.h): the marker detector's centroids depend on it being
  // right (docs/edge.md "Chroma siting"). BGR frames: ignored (converted with the centre-sited 2 × 2 average).
  ChromaSiting siting = ChromaSiting::kCentre;
};

// A view of one contiguous buffer of `size` bytes laid out as libcamera and V4L2 deliver it, with `stride` the
// Y (BGR: the only) plane's row stride in bytes, 0 = tightly packed:
//   NV12: Y rows of `stride`, then height/2 CbCr rows of the same stride (at offset stride·height);
//   I420: Y rows of `stride`, then Cb and Cr planes of height/2 rows of stride/2 each;
//   BGR:  rows of `stride` ≥ 3·width.
// Returns false with *why set (e.g. "nv12 frame: buffer has 3110399 bytes, 1920x1080 with stride 1920 needs
// 3110400") for an odd or non-positive size, a stride below the row's bytes (or odd for I420), a null buffer or
// a buffer too short; *out is then unchanged.
[[nodiscard]] bool MakeFrameView(PixelFormat format, const uint8_t* data, std::size_t size, int width, int height,
                                 std::size_t stride, FrameView* out, std::string* why);

// Checks a hand-made view the same way (planes non-null, even size, strides large enough). Buffer lengths cannot
// be checked here; MakeFrameView checks them.
[[nodiscard]] bool CheckFrameView(const FrameView& frame, std::string* why);

// BGR → NV12 with the simulator's kernel (common/image/yuv.h BgrToYuv420: each 2 × 2 block's chroma from the
// mean R'G'B' of the block, Y per pixel, rounded to nearest), into `nv12` (tightly packed, width·height·3/2 bytes;
// resized). The BGR path of the detector uses it, so that a BGR frame and its NV12 conversion give the same
// detections. `bgr` must be a valid BGR view.
void ConvertBgrToNv12(const FrameView& bgr, YuvMatrix matrix, uint8_t* nv12);

}  // namespace lightcap::edge
