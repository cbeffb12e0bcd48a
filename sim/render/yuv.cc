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

const char* ChromaSubsamplingName(ChromaSubsampling subsampling) {
  switch (subsampling) {
    case ChromaSubsampling::kAverage2x2: return "average_2x2";
    case ChromaSubsampling::kTopLeft: return "top_left";
    case ChromaSubsampling::kMpeg2Left: return "mpeg2_left";
    case ChromaSubsampling::kJpegCentre: return "jpeg_centre";
    case ChromaSubsampling::kIspLowPass: return "isp_low_pass";
  }
  return "unknown";
}

ChromaSiting SitingOf(ChromaSubsampling subsampling) {
  switch (subsampling) {
    case ChromaSubsampling::kAverage2x2:
    case ChromaSubsampling::kJpegCentre: return ChromaSiting::kCentre;
    case ChromaSubsampling::kTopLeft: return ChromaSiting::kTopLeft;
    case ChromaSubsampling::kMpeg2Left:
    case ChromaSubsampling::kIspLowPass: return ChromaSiting::kLeft;
  }
  return ChromaSiting::kCentre;
}

namespace {

// Taps of one axis: offsets from the block's first pixel (2i or 2j) and weights summing to 1.
struct Taps {
  std::vector<int> offset;
  std::vector<double> weight;
};

void FilterOf(ChromaSubsampling s, Taps* x, Taps* y) {
  switch (s) {
    case ChromaSubsampling::kAverage2x2: *x = *y = {{0, 1}, {0.5, 0.5}}; return;
    case ChromaSubsampling::kTopLeft: *x = *y = {{0}, {1.0}}; return;
    case ChromaSubsampling::kMpeg2Left:
      *x = {{-1, 0, 1}, {0.25, 0.5, 0.25}};
      *y = {{0, 1}, {0.5, 0.5}};
      return;
    case ChromaSubsampling::kJpegCentre: *x = *y = {{-1, 0, 1, 2}, {0.125, 0.375, 0.375, 0.125}}; return;
    case ChromaSubsampling::kIspLowPass:
      *x = {{-2, -1, 0, 1, 2}, {1.0 / 16, 4.0 / 16, 6.0 / 16, 4.0 / 16, 1.0 / 16}};
      *y = {{-1, 0, 1, 2}, {0.125, 0.375, 0.375, 0.125}};
      return;
  }
}

}  // namespace

std::vector<uint8_t> BgrToYuv420Subsampled(const cv::Mat& bgr, ChromaSubsampling subsampling, bool nv12,
                                           YuvMatrix matrix) {
  CheckInput(bgr, "BgrToYuv420Subsampled");
  const Coefficients c = CoefficientsOf(matrix);
  const double kg = 1.0 - c.kr - c.kb;
  const int w = bgr.cols, h = bgr.rows, cw = w / 2, ch = h / 2;
  std::vector<uint8_t> out(static_cast<size_t>(w) * h * 3 / 2);
  // Per pixel Y' (0…1) and Cb', Cr' (−½…½) of the gamma-encoded R'G'B'.
  std::vector<double> cb(static_cast<size_t>(w) * h), cr(cb.size());
  for (int j = 0; j < h; ++j) {
    const uint8_t* row = bgr.ptr<uint8_t>(j);
    for (int i = 0; i < w; ++i) {
      const double b = row[3 * i] / 255.0, g = row[3 * i + 1] / 255.0, r = row[3 * i + 2] / 255.0;
      const double yp = c.kr * r + kg * g + c.kb * b;
      out[static_cast<size_t>(j) * w + i] = ToByte(c.y_offset + c.y_scale * yp);
      cb[static_cast<size_t>(j) * w + i] = (b - yp) / (2.0 * (1.0 - c.kb));
      cr[static_cast<size_t>(j) * w + i] = (r - yp) / (2.0 * (1.0 - c.kr));
    }
  }
  Taps tx, ty;
  FilterOf(subsampling, &tx, &ty);
  uint8_t* chroma = out.data() + static_cast<size_t>(w) * h;
  for (int j = 0; j < ch; ++j) {
    for (int i = 0; i < cw; ++i) {
      double sb = 0, sr = 0;
      for (size_t a = 0; a < ty.offset.size(); ++a) {
        const int yy = std::clamp(2 * j + ty.offset[a], 0, h - 1);
        for (size_t b = 0; b < tx.offset.size(); ++b) {
          const int xx = std::clamp(2 * i + tx.offset[b], 0, w - 1);
          const double wgt = ty.weight[a] * tx.weight[b];
          sb += wgt * cb[static_cast<size_t>(yy) * w + xx];
          sr += wgt * cr[static_cast<size_t>(yy) * w + xx];
        }
      }
      const uint8_t u = ToByte(128.0 + c.c_scale * sb), v = ToByte(128.0 + c.c_scale * sr);
      const size_t k = static_cast<size_t>(j) * cw + i;
      if (nv12) {
        chroma[2 * k] = u, chroma[2 * k + 1] = v;
      } else {
        chroma[k] = u, chroma[static_cast<size_t>(cw) * ch + k] = v;
      }
    }
  }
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
