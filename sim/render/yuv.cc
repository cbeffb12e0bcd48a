// BGR ↔ NV12 / I420 with BT.601 / BT.709 matrices, limited or full range.
#include "sim/render/yuv.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lightcap::sim {
namespace {

struct Coefficients {
  double kr, kb;
  double y_scale, y_offset, c_scale;  // Y = y_offset + y_scale·Y'; C = 128 + c_scale·C'
};

Coefficients CoefficientsOf(YuvMatrix m) {
  switch (m) {
    case YuvMatrix::kBt601Limited: return {0.299, 0.114, 219.0, 16.0, 224.0};
    case YuvMatrix::kBt709Limited: return {0.2126, 0.0722, 219.0, 16.0, 224.0};
    case YuvMatrix::kBt601Full: return {0.299, 0.114, 255.0, 0.0, 255.0};
  }
  return {0.299, 0.114, 219.0, 16.0, 224.0};
}

uint8_t ToByte(double v) { return static_cast<uint8_t>(std::clamp(std::floor(v + 0.5), 0.0, 255.0)); }

void CheckSize(int width, int height, const char* what) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0) {
    throw std::invalid_argument(std::string(what) + ": width and height must be even and > 0, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
}

// Writes Y into y_plane and the block chroma through cb(i, j) / cr(i, j) destinations.
template <typename CbAt, typename CrAt>
void Convert(const cv::Mat& bgr, YuvMatrix matrix, uint8_t* y_plane, CbAt cb_at, CrAt cr_at, const char* what) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument(std::string(what) + ": input must be CV_8UC3 BGR");
  CheckSize(bgr.cols, bgr.rows, what);
  const Coefficients c = CoefficientsOf(matrix);
  const double kg = 1.0 - c.kr - c.kb;
  // On 0…255 inputs: Y = y_offset + (y_scale/255)·(Kr·R + Kg·G + Kb·B), C = 128 + (c_scale/255)·(…).
  const double ys = c.y_scale / 255.0, cs = c.c_scale / 255.0;
  const double cb_k = cs / (2.0 * (1.0 - c.kb)), cr_k = cs / (2.0 * (1.0 - c.kr));
  for (int j = 0; j < bgr.rows; j += 2) {
    const uint8_t* r0 = bgr.ptr<uint8_t>(j);
    const uint8_t* r1 = bgr.ptr<uint8_t>(j + 1);
    uint8_t* y0 = y_plane + static_cast<size_t>(j) * bgr.cols;
    uint8_t* y1 = y0 + bgr.cols;
    for (int i = 0; i < bgr.cols; i += 2) {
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
      cb_at(i / 2, j / 2) = ToByte(128.0 + cb_k * (sb - luma));
      cr_at(i / 2, j / 2) = ToByte(128.0 + cr_k * (sr - luma));
    }
  }
}

template <typename CbAt, typename CrAt>
cv::Mat Back(const uint8_t* y_plane, int width, int height, YuvMatrix matrix, CbAt cb_at, CrAt cr_at) {
  const Coefficients c = CoefficientsOf(matrix);
  const double kg = 1.0 - c.kr - c.kb;
  cv::Mat bgr(height, width, CV_8UC3);
  for (int j = 0; j < height; ++j) {
    const uint8_t* yr = y_plane + static_cast<size_t>(j) * width;
    uint8_t* out = bgr.ptr<uint8_t>(j);
    for (int i = 0; i < width; ++i) {
      const double yp = (yr[i] - c.y_offset) / c.y_scale;  // Y' in [0, 1]
      const double cb = (cb_at(i / 2, j / 2) - 128.0) / c.c_scale;
      const double cr = (cr_at(i / 2, j / 2) - 128.0) / c.c_scale;
      const double r = yp + 2.0 * (1.0 - c.kr) * cr;
      const double b = yp + 2.0 * (1.0 - c.kb) * cb;
      const double g = (yp - c.kr * r - c.kb * b) / kg;
      out[3 * i + 0] = ToByte(255.0 * b);
      out[3 * i + 1] = ToByte(255.0 * g);
      out[3 * i + 2] = ToByte(255.0 * r);
    }
  }
  return bgr;
}

void CheckBuffer(size_t size, int width, int height, const char* what) {
  CheckSize(width, height, what);
  const size_t expected = static_cast<size_t>(width) * height * 3 / 2;
  if (size != expected) {
    throw std::invalid_argument(std::string(what) + ": buffer has " + std::to_string(size) + " bytes, " +
                                std::to_string(width) + "x" + std::to_string(height) + " needs " +
                                std::to_string(expected));
  }
}

}  // namespace

std::vector<uint8_t> BgrToNv12(const cv::Mat& bgr, YuvMatrix matrix) {
  std::vector<uint8_t> out(static_cast<size_t>(bgr.cols) * bgr.rows * 3 / 2);
  uint8_t* uv = out.data() + static_cast<size_t>(bgr.cols) * bgr.rows;
  const int cw = bgr.cols / 2;
  Convert(
      bgr, matrix, out.data(), [&](int i, int j) -> uint8_t& { return uv[2 * (static_cast<size_t>(j) * cw + i)]; },
      [&](int i, int j) -> uint8_t& { return uv[2 * (static_cast<size_t>(j) * cw + i) + 1]; }, "BgrToNv12");
  return out;
}

std::vector<uint8_t> BgrToI420(const cv::Mat& bgr, YuvMatrix matrix) {
  const size_t ny = static_cast<size_t>(bgr.cols) * bgr.rows;
  std::vector<uint8_t> out(ny * 3 / 2);
  uint8_t* u = out.data() + ny;
  uint8_t* v = u + ny / 4;
  const int cw = bgr.cols / 2;
  Convert(
      bgr, matrix, out.data(), [&](int i, int j) -> uint8_t& { return u[static_cast<size_t>(j) * cw + i]; },
      [&](int i, int j) -> uint8_t& { return v[static_cast<size_t>(j) * cw + i]; }, "BgrToI420");
  return out;
}

cv::Mat Nv12ToBgr(const std::vector<uint8_t>& nv12, int width, int height, YuvMatrix matrix) {
  CheckBuffer(nv12.size(), width, height, "Nv12ToBgr");
  const uint8_t* uv = nv12.data() + static_cast<size_t>(width) * height;
  const int cw = width / 2;
  return Back(
      nv12.data(), width, height, matrix, [&](int i, int j) { return uv[2 * (static_cast<size_t>(j) * cw + i)]; },
      [&](int i, int j) { return uv[2 * (static_cast<size_t>(j) * cw + i) + 1]; });
}

cv::Mat I420ToBgr(const std::vector<uint8_t>& i420, int width, int height, YuvMatrix matrix) {
  CheckBuffer(i420.size(), width, height, "I420ToBgr");
  const size_t ny = static_cast<size_t>(width) * height;
  const uint8_t* u = i420.data() + ny;
  const uint8_t* v = u + ny / 4;
  const int cw = width / 2;
  return Back(
      i420.data(), width, height, matrix, [&](int i, int j) { return u[static_cast<size_t>(j) * cw + i]; },
      [&](int i, int j) { return v[static_cast<size_t>(j) * cw + i]; });
}

YuvBound YuvRoundTripBound(YuvMatrix matrix) {
  const Coefficients c = CoefficientsOf(matrix);
  const double kg = 1.0 - c.kr - c.kb;
  const double dy = 0.5 / c.y_scale, dc = 0.5 / c.c_scale;  // half steps of Y' and of Cb, Cr
  const double db = dy + 2.0 * (1.0 - c.kb) * dc;
  const double dr = dy + 2.0 * (1.0 - c.kr) * dc;
  // G' = Y' − (2·Kb·(1 − Kb)/Kg)·Cb − (2·Kr·(1 − Kr)/Kg)·Cr.
  const double dg = dy + (2.0 * c.kb * (1.0 - c.kb) / kg + 2.0 * c.kr * (1.0 - c.kr) / kg) * dc;
  return YuvBound{{255.0 * db, 255.0 * dg, 255.0 * dr}};
}

}  // namespace lightcap::sim
