// BGR ↔ NV12 / I420 with BT.601 / BT.709 matrices, limited or full range.
#include "sim/render/yuv.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lightcap::sim {
namespace {

using Coefficients = YuvCoefficients;

uint8_t ToByte(double v) { return static_cast<uint8_t>(std::clamp(std::floor(v + 0.5), 0.0, 255.0)); }

void CheckSize(int width, int height, const char* what) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0) {
    throw std::invalid_argument(std::string(what) + ": width and height must be even and > 0, got " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
}

void CheckInput(const cv::Mat& bgr, const char* what) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument(std::string(what) + ": input must be CV_8UC3 BGR");
  CheckSize(bgr.cols, bgr.rows, what);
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
  CheckInput(bgr, "BgrToNv12");
  const size_t w = static_cast<size_t>(bgr.cols);
  std::vector<uint8_t> out(w * bgr.rows * 3 / 2);
  uint8_t* uv = out.data() + w * bgr.rows;
  BgrToYuv420(bgr.data, bgr.step, bgr.cols, bgr.rows, matrix, out.data(), w, uv, uv + 1, w, 2);
  return out;
}

std::vector<uint8_t> BgrToI420(const cv::Mat& bgr, YuvMatrix matrix) {
  CheckInput(bgr, "BgrToI420");
  const size_t w = static_cast<size_t>(bgr.cols), ny = w * bgr.rows;
  std::vector<uint8_t> out(ny * 3 / 2);
  uint8_t* u = out.data() + ny;
  uint8_t* v = u + ny / 4;
  BgrToYuv420(bgr.data, bgr.step, bgr.cols, bgr.rows, matrix, out.data(), w, u, v, w / 2, 1);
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
