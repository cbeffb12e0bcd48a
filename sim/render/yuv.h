// BGR ↔ YUV 4:2:0 (NV12, I420) conversion with a documented Y'CbCr matrix, as libcamera delivers frames.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <vector>

namespace lightcap::sim {

// The Y'CbCr encoding of 8-bit R'G'B' (gamma-encoded, as in the rendered BGR frames), with Kr, Kb of the
// matrix standard:  Y' = Kr·R' + (1 − Kr − Kb)·G' + Kb·B',  Cb = (B' − Y')/(2·(1 − Kb)),  Cr = (R' − Y')/(2·(1 − Kr))
// (R', G', B', Y' in [0, 1]; Cb, Cr in [−0.5, 0.5]), quantised as
//   limited ("studio") range: Y = 16 + 219·Y',  Cb/Cr = 128 + 224·C   (Y in [16, 235], C in [16, 240])
//   full range:               Y = 255·Y',       Cb/Cr = 128 + 255·C   (clamped to [0, 255])
// and rounded to nearest. libcamera names these ColorSpace::Smpte170m (BT.601, limited), ColorSpace::Rec709
// (BT.709, limited) and ColorSpace::Sycc (BT.601, full; JPEG). rpicam-apps asks for Rec709 on video streams of
// 1280×720 and more, Smpte170m below, Sycc for stills; the edge's libcamera stream configuration sets which one
// a real unit delivers, and the simulator must be told the same.
enum class YuvMatrix {
  kBt601Limited,  // SMPTE 170M / BT.601, Kr = 0.299, Kb = 0.114, limited range (the default)
  kBt709Limited,  // BT.709, Kr = 0.2126, Kb = 0.0722, limited range
  kBt601Full,     // sYCC / JPEG: BT.601 matrix, full range
};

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
