// Y'CbCr matrices and the BGR → YUV 4:2:0 kernel shared by the edge's detector (edge/detect/frame_view.h) and
// the simulator's frame encoder (sim/render/yuv.h), so that both give the same bytes for the same frame.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lightcap {

// The Y'CbCr encoding of 8-bit R'G'B' (gamma-encoded), with Kr, Kb of the matrix standard:
//   Y' = Kr·R' + (1 − Kr − Kb)·G' + Kb·B',  Cb = (B' − Y')/(2·(1 − Kb)),  Cr = (R' − Y')/(2·(1 − Kr))
// (R', G', B', Y' in [0, 1]; Cb, Cr in [−0.5, 0.5]), quantised as
//   limited ("studio") range: Y = 16 + 219·Y',  Cb/Cr = 128 + 224·C   (Y in [16, 235], C in [16, 240])
//   full range:               Y = 255·Y',       Cb/Cr = 128 + 255·C   (clamped to [0, 255])
// and rounded to nearest. libcamera names these ColorSpace::Smpte170m (BT.601, limited), ColorSpace::Rec709
// (BT.709, limited) and ColorSpace::Sycc (BT.601, full; JPEG). rpicam-apps asks for Rec709 on video streams of
// 1280×720 and more, Smpte170m below, Sycc for stills.
enum class YuvMatrix {
  kBt601Limited,  // SMPTE 170M / BT.601, Kr = 0.299, Kb = 0.114, limited range (the default)
  kBt709Limited,  // BT.709, Kr = 0.2126, Kb = 0.0722, limited range
  kBt601Full,     // sYCC / JPEG: BT.601 matrix, full range
};
const char* YuvMatrixName(YuvMatrix matrix);  // "bt601_limited", "bt709_limited", "bt601_full"

// Where each 4:2:0 chroma sample sits in the luma grid: the centre (first moment) of the filter that made it
// from the full-resolution chroma. The marker detector places a sample's chroma there (docs/edge.md "Chroma
// siting"); the filter's width does not matter to it, only its centre.
//   kCentre:  between the 4 luma samples of its 2 × 2 block (JPEG, H.261; the 2 × 2 average of BgrToYuv420 and
//             any filter symmetric about the block centre)
//   kLeft:    cosited horizontally with the block's left column, between its rows vertically (MPEG-2, H.264 and
//             H.265 default, "left" in Annex E's chroma_sample_loc_type 0)
//   kTopLeft: cosited with the block's top-left luma sample (OpenCV's cvtColor BGR2YUV_I420, DV PAL,
//             chroma_sample_loc_type 2)
enum class ChromaSiting { kCentre, kLeft, kTopLeft };
const char* ChromaSitingName(ChromaSiting siting);  // "centre", "left", "top_left"
// The sample's position relative to its block's centre, in luma pixels (x right, y down): (0, 0), (−½, 0), (−½, −½).
void ChromaSiteOffset(ChromaSiting siting, double* dx, double* dy);

// The constants of a matrix: Y = y_offset + y_scale·Y', C = 128 + c_scale·C'.
struct YuvCoefficients {
  double kr, kb, y_scale, y_offset, c_scale;
};
YuvCoefficients CoefficientsOf(YuvMatrix matrix);

// BGR (8-bit, rows `bgr_stride` bytes apart) → Y per pixel and 4:2:0 chroma with centre siting: each Cb/Cr
// sample is the chroma of the mean R'G'B' of its 2 × 2 block, rounded to nearest. Width and height must be even
// (not checked). Chroma sample (i, j) goes to cb[j·c_stride + i·c_step] and cr[j·c_stride + i·c_step]: NV12 is
// cr = cb + 1, c_step 2, c_stride = width; I420 is separate planes, c_step 1, c_stride = width/2.
void BgrToYuv420(const uint8_t* bgr, std::size_t bgr_stride, int width, int height, YuvMatrix matrix, uint8_t* y,
                 std::size_t y_stride, uint8_t* cb, uint8_t* cr, std::size_t c_stride, std::size_t c_step);

}  // namespace lightcap
