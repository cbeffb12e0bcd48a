// Y'CbCr matrices and the BGR → YUV 4:2:0 kernel (common/image/yuv.h).
#include "common/image/yuv.h"

#include <algorithm>
#include <cmath>

namespace lightcap {
namespace {

uint8_t ToByte(double v) { return static_cast<uint8_t>(std::clamp(std::floor(v + 0.5), 0.0, 255.0)); }

}  // namespace

const char* YuvMatrixName(YuvMatrix matrix) {
  switch (matrix) {
    case YuvMatrix::kBt601Limited: return "bt601_limited";
    case YuvMatrix::kBt709Limited: return "bt709_limited";
    case YuvMatrix::kBt601Full: return "bt601_full";
  }
  return "unknown";
}

const char* ChromaSitingName(ChromaSiting siting) {
  switch (siting) {
    case ChromaSiting::kCentre: return "centre";
    case ChromaSiting::kLeft: return "left";
    case ChromaSiting::kTopLeft: return "top_left";
  }
  return "unknown";
}

void ChromaSiteOffset(ChromaSiting siting, double* dx, double* dy) {
  *dx = siting == ChromaSiting::kCentre ? 0.0 : -0.5;
  *dy = siting == ChromaSiting::kTopLeft ? -0.5 : 0.0;
}

YuvCoefficients CoefficientsOf(YuvMatrix matrix) {
  switch (matrix) {
    case YuvMatrix::kBt601Limited: return {0.299, 0.114, 219.0, 16.0, 224.0};
    case YuvMatrix::kBt709Limited: return {0.2126, 0.0722, 219.0, 16.0, 224.0};
    case YuvMatrix::kBt601Full: return {0.299, 0.114, 255.0, 0.0, 255.0};
  }
  return {0.299, 0.114, 219.0, 16.0, 224.0};
}

void BgrToYuv420(const uint8_t* bgr, std::size_t bgr_stride, int width, int height, YuvMatrix matrix, uint8_t* y,
                 std::size_t y_stride, uint8_t* cb, uint8_t* cr, std::size_t c_stride, std::size_t c_step) {
  const YuvCoefficients c = CoefficientsOf(matrix);
  const double kg = 1.0 - c.kr - c.kb;
  // On 0…255 inputs: Y = y_offset + (y_scale/255)·(Kr·R + Kg·G + Kb·B), C = 128 + (c_scale/255)·(…).
  const double ys = c.y_scale / 255.0, cs = c.c_scale / 255.0;
  const double cb_k = cs / (2.0 * (1.0 - c.kb)), cr_k = cs / (2.0 * (1.0 - c.kr));
  for (int j = 0; j < height; j += 2) {
    const uint8_t* r0 = bgr + bgr_stride * static_cast<std::size_t>(j);
    const uint8_t* r1 = r0 + bgr_stride;
    uint8_t* y0 = y + y_stride * static_cast<std::size_t>(j);
    uint8_t* y1 = y0 + y_stride;
    uint8_t* cb_row = cb + c_stride * static_cast<std::size_t>(j / 2);
    uint8_t* cr_row = cr + c_stride * static_cast<std::size_t>(j / 2);
    for (int i = 0; i < width; i += 2) {
      double sb = 0, sg = 0, sr = 0;
      for (int d = 0; d < 2; ++d) {
        const uint8_t* p0 = r0 + 3 * (i + d);
        const uint8_t* p1 = r1 + 3 * (i + d);
        y0[i + d] = ToByte(c.y_offset + ys * (c.kr * p0[2] + kg * p0[1] + c.kb * p0[0]));
        y1[i + d] = ToByte(c.y_offset + ys * (c.kr * p1[2] + kg * p1[1] + c.kb * p1[0]));
        sb += p0[0] + p1[0];
        sg += p0[1] + p1[1];
        sr += p0[2] + p1[2];
      }
      sb *= 0.25, sg *= 0.25, sr *= 0.25;
      const double luma = c.kr * sr + kg * sg + c.kb * sb;
      const std::size_t at = static_cast<std::size_t>(i / 2) * c_step;
      cb_row[at] = ToByte(128.0 + cb_k * (sb - luma));
      cr_row[at] = ToByte(128.0 + cr_k * (sr - luma));
    }
  }
}

}  // namespace lightcap
