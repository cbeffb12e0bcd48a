// BGR ↔ YUV 4:2:0 (NV12, I420) conversion with a documented Y'CbCr matrix, as libcamera delivers frames.
#pragma once

#include <cstdint>

#include "common/image/yuv.h"
#include <opencv2/core/mat.hpp>
#include <vector>

namespace lightcap::sim {

// The Y'CbCr matrices (BT.601/BT.709, limited/full range) are common/image/yuv.h's, shared with the edge's
// detector; the edge's libcamera stream configuration sets which one a real unit delivers, and the simulator
// must be told the same.
using lightcap::ChromaSiting;
using lightcap::YuvMatrix;

// Layout (width and height must be even; throws std::invalid_argument otherwise, or for a non-CV_8UC3 input):
//   NV12: the Y plane (width × height bytes, row-major, no padding), then one plane of interleaved Cb, Cr pairs
//         ((width/2) × (height/2) pairs);  I420 (YUV420 planar): Y, then Cb, then Cr, each (width/2) × (height/2).
// Both are width·height·3/2 bytes. Chroma is 4:2:0 with centre siting: each Cb/Cr sample is the chroma of the
// mean R'G'B' of its 2 × 2 block (the conversion is linear, so this equals the mean of the four pixels' chroma).
std::vector<uint8_t> BgrToNv12(const cv::Mat& bgr, YuvMatrix matrix = YuvMatrix::kBt601Limited);
std::vector<uint8_t> BgrToI420(const cv::Mat& bgr, YuvMatrix matrix = YuvMatrix::kBt601Limited);

// How a camera (or encoder) made its 4:2:0 chroma: the filter over the full-resolution chroma and where its
// samples sit. An implementation of its own (per-pixel Y'CbCr in double, then the filter, then rounding),
// independent of common/image/yuv.h's kernel, so that detector tests see chroma the detector's code did not make.
// Filters are separable, taps clamped at the frame's edges; with x0 = 2i, y0 = 2j the block's top-left pixel:
//   kAverage2x2: mean of the 2 × 2 block (the project's kernel; ChromaSiting::kCentre)
//   kTopLeft:    the pixel (x0, y0) alone, as OpenCV's cvtColor(COLOR_BGR2YUV_I420) does (kTopLeft)
//   kMpeg2Left:  [1 2 1]/4 on x0 − 1, x0, x0 + 1; mean of rows y0, y0 + 1 (MPEG-2 / H.264 left siting; kLeft)
//   kJpegCentre: [1 3 3 1]/8 on x0 − 1 … x0 + 2 and on y0 − 1 … y0 + 2 (JPEG centre siting, triangle; kCentre)
//   kIspLowPass: [1 4 6 4 1]/16 on x0 − 2 … x0 + 2, [1 3 3 1]/8 on y0 − 1 … y0 + 2: an ISP's anti-alias low-pass
//                then left-sited decimation (kLeft)
enum class ChromaSubsampling { kAverage2x2, kTopLeft, kMpeg2Left, kJpegCentre, kIspLowPass };
const char* ChromaSubsamplingName(ChromaSubsampling subsampling);  // "average_2x2", "top_left", ...
ChromaSiting SitingOf(ChromaSubsampling subsampling);              // where its samples sit (common/image/yuv.h)
// All five, for tests that loop over them.
inline constexpr ChromaSubsampling kAllChromaSubsamplings[] = {
    ChromaSubsampling::kAverage2x2, ChromaSubsampling::kTopLeft, ChromaSubsampling::kMpeg2Left,
    ChromaSubsampling::kJpegCentre, ChromaSubsampling::kIspLowPass};

// BGR → NV12 (nv12 = true) or I420 with `subsampling`'s chroma, the layouts above. Throws like BgrToNv12.
std::vector<uint8_t> BgrToYuv420Subsampled(const cv::Mat& bgr, ChromaSubsampling subsampling, bool nv12,
                                           YuvMatrix matrix = YuvMatrix::kBt601Limited);

// The inverse (CV_8UC3 BGR): each 2 × 2 block takes its chroma sample (nearest-neighbour upsampling), then the
// inverse matrix, rounded and clamped to [0, 255]. Throws std::invalid_argument for odd sizes or a buffer of the
// wrong length. For an image whose colour is constant over each 2 × 2 block, BGR → YUV → BGR differs from the
// input by at most the quantisation bound YuvRoundTripBound(matrix) per channel.
cv::Mat Nv12ToBgr(const std::vector<uint8_t>& nv12, int width, int height, YuvMatrix matrix = YuvMatrix::kBt601Limited);
cv::Mat I420ToBgr(const std::vector<uint8_t>& i420, int width, int height, YuvMatrix matrix = YuvMatrix::kBt601Limited);

// Worst-case |BGR → YUV → BGR − BGR| per channel (8-bit DN, before the final rounding) for block-constant colour:
// half a Y step and half a chroma step through the inverse matrix. Index 0, 1, 2 = B, G, R. The result is an
// integer error of at most floor(bound + 0.5).
struct YuvBound {
  double bgr[3];
};
YuvBound YuvRoundTripBound(YuvMatrix matrix);

}  // namespace lightcap::sim
