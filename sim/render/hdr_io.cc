// Writing and reading linear HDR images as OpenEXR or Radiance RGBE through OpenCV.
#include "sim/render/hdr_io.h"

#include "sim/render/random.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <vector>

namespace lightcap::sim {
namespace {

bool Fail(std::string* why, const std::string& text) {
  if (why != nullptr) *why = text;
  return false;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Dithers every channel by u·LSB of the pixel's shared exponent, u ∈ [0, 1) from a hash of (x, y, channel), so
// that RGBE's truncation becomes unbiased stochastic rounding: E[read back] = value, errors independent between
// pixels. Deterministic: the same image always writes the same bytes.
cv::Mat DitherForRgbe(const cv::Mat& image) {
  cv::Mat out = image.clone();
  for (int y = 0; y < out.rows; ++y) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < out.cols; ++x) {
      const float m = std::max({row[x][0], row[x][1], row[x][2]});
      if (!(m > 1e-32f)) continue;  // RGBE stores it as 0
      int e;
      std::frexp(m, &e);  // m = f·2^e, f ∈ [0.5, 1): mantissa LSB = 2^(e − 8)
      const float lsb = std::ldexp(1.0f, e - 8);
      uint64_t state = (static_cast<uint64_t>(y) << 32) ^ static_cast<uint64_t>(x);
      const uint64_t bits = SplitMix64(&state);
      for (int c = 0; c < 3; ++c) {
        const float u = static_cast<float>((bits >> (16 * c)) & 0xFFFF) * (1.0f / 65536.0f);
        if (row[x][c] > 0) row[x][c] += u * lsb;
      }
    }
  }
  return out;
}

}  // namespace

bool WriteRadianceHdr(const std::filesystem::path& path, const cv::Mat& image, std::string* why) {
  if (image.type() != CV_32FC3 || image.empty()) {
    return Fail(why, path.string() + ": only non-empty CV_32FC3 images are written as HDR");
  }
  const std::string ext = Lower(path.extension().string());
  try {
    bool ok = false;
    if (ext == ".exr") {
      ok = cv::imwrite(path.string(), image,
                       {cv::IMWRITE_EXR_TYPE, cv::IMWRITE_EXR_TYPE_FLOAT, cv::IMWRITE_EXR_COMPRESSION,
                        cv::IMWRITE_EXR_COMPRESSION_ZIP});
    } else if (ext == ".hdr") {
      ok = cv::imwrite(path.string(), DitherForRgbe(image));
    } else {
      return Fail(why, path.string() + ": unknown HDR extension '" + ext + "' (expected .exr or .hdr)");
    }
    if (!ok) return Fail(why, path.string() + ": OpenCV could not write the file");
  } catch (const cv::Exception& e) {
    return Fail(why, path.string() + ": " + e.what());
  }
  return true;
}

cv::Mat ReadRadianceHdr(const std::filesystem::path& path, std::string* why) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    Fail(why, path.string() + ": no such file");
    return {};
  }
  cv::Mat image;
  try {
    image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    Fail(why, path.string() + ": " + e.what());
    return {};
  }
  if (image.empty()) {
    Fail(why, path.string() + ": OpenCV could not read it as an image");
    return {};
  }
  if (image.channels() != 3) {
    Fail(why, path.string() + ": expected 3 channels, got " + std::to_string(image.channels()));
    return {};
  }
  if (image.depth() != CV_32F) image.convertTo(image, CV_32F);
  return image;
}

}  // namespace lightcap::sim
