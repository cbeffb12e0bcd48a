// FrameView construction and checks, and the BGR → NV12 conversion of the BGR path.
#include "edge/detect/frame_view.h"

#include <algorithm>
#include <cmath>

namespace lightcap::edge {
namespace {

std::string SizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

bool Fail(std::string* why, std::string text) {
  if (why != nullptr) *why = std::move(text);
  return false;
}

const char* FormatName(PixelFormat format) {
  switch (format) {
    case PixelFormat::kNv12: return "nv12";
    case PixelFormat::kI420: return "i420";
    case PixelFormat::kBgr: return "bgr";
  }
  return "unknown";
}

}  // namespace

bool CheckFrameView(const FrameView& f, std::string* why) {
  const std::string what = std::string(FormatName(f.format)) + " frame: ";
  if (f.width <= 0 || f.height <= 0 || f.width % 2 != 0 || f.height % 2 != 0) {
    return Fail(why, what + "width and height must be even and > 0, got " + SizeText(f.width, f.height));
  }
  const std::size_t w = static_cast<std::size_t>(f.width);
  const int planes = f.format == PixelFormat::kBgr ? 1 : f.format == PixelFormat::kNv12 ? 2 : 3;
  for (int k = 0; k < planes; ++k) {
    const std::size_t row = f.format == PixelFormat::kBgr ? 3 * w : (k == 0 || f.format == PixelFormat::kNv12) ? w : w / 2;
    if (f.plane[k] == nullptr) return Fail(why, what + "plane " + std::to_string(k) + " is null");
    if (f.stride[k] < row) {
      return Fail(why, what + "stride of plane " + std::to_string(k) + " is " + std::to_string(f.stride[k]) +
                           " bytes, below the row's " + std::to_string(row));
    }
  }
  return true;
}

bool MakeFrameView(PixelFormat format, const uint8_t* data, std::size_t size, int width, int height,
                   std::size_t stride, FrameView* out, std::string* why) {
  const std::string what = std::string(FormatName(format)) + " frame: ";
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0) {
    return Fail(why, what + "width and height must be even and > 0, got " + SizeText(width, height));
  }
  if (data == nullptr) return Fail(why, what + "buffer is null");
  const std::size_t w = static_cast<std::size_t>(width), h = static_cast<std::size_t>(height);
  const std::size_t row = format == PixelFormat::kBgr ? 3 * w : w;
  if (stride == 0) stride = row;
  if (stride < row) {
    return Fail(why, what + "stride " + std::to_string(stride) + " is below the row's " + std::to_string(row) +
                         " bytes for width " + std::to_string(width));
  }
  if (format == PixelFormat::kI420 && stride % 2 != 0) {
    return Fail(why, what + "stride " + std::to_string(stride) + " must be even (chroma rows are stride/2)");
  }
  const std::size_t needed = format == PixelFormat::kBgr ? stride * h : stride * h + stride * (h / 2);
  if (size < needed) {
    return Fail(why, what + "buffer has " + std::to_string(size) + " bytes, " + SizeText(width, height) +
                         " with stride " + std::to_string(stride) + " needs " + std::to_string(needed));
  }
  FrameView f;
  f.format = format;
  f.width = width;
  f.height = height;
  f.plane[0] = data;
  f.stride[0] = stride;
  if (format == PixelFormat::kNv12) {
    f.plane[1] = data + stride * h;
    f.stride[1] = stride;
  } else if (format == PixelFormat::kI420) {
    f.plane[1] = data + stride * h;
    f.plane[2] = f.plane[1] + (stride / 2) * (h / 2);
    f.stride[1] = f.stride[2] = stride / 2;
  }
  *out = f;
  return true;
}

void ConvertBgrToNv12(const FrameView& bgr, YuvMatrix matrix, uint8_t* nv12) {
  const std::size_t w = static_cast<std::size_t>(bgr.width);
  uint8_t* uv = nv12 + w * static_cast<std::size_t>(bgr.height);
  BgrToYuv420(bgr.plane[0], bgr.stride[0], bgr.width, bgr.height, matrix, nv12, w, uv, uv + 1, w, 2);
}

}  // namespace lightcap::edge
