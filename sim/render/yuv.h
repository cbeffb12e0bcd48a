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
using lightcap::YuvMatrix;

// Layout (width and height must be even; throws std::invalid_argument otherwise, or for a non-CV_8UC3 input):
//   NV12: the Y plane (width × height bytes, row-major, no padding), then one plane of interleaved Cb, Cr pairs
//         ((width/2) × (height/2) pairs);  I420 (YUV420 planar): Y, then Cb, then Cr, each (width/2) × (height/2).
// Both are width·height·3/2 bytes. Chroma is 4:2:0 with centre siting: each Cb/Cr sample is the chroma of the
// mean R'G'B' of its 2 × 2 block (the conversion is linear, so this equals the mean of the four pixels' chroma).
std::vector<uint8_t> BgrToNv12(const cv::Mat& bgr, YuvMatrix matrix = YuvMatrix::kBt601Limited);
std::vector<uint8_t> BgrToI420(const cv::Mat& bgr, YuvMatrix matrix = YuvMatrix::kBt601Limited);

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
