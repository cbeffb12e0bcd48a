// Kannala–Brandt fisheye camera, parameters as OpenCV's cv::fisheye, valid past 90° off-axis.
#pragma once

namespace lightcap {

// Parameter order (OpenCV cv::fisheye, skew 0): fx fy cx cy k1 k2 k3 k4.
struct KannalaBrandt {
  static constexpr const char* kName = "kannala_brandt";
  static constexpr int kNumParams = 8;
  static constexpr int kNumDistortion = 4;
};

}  // namespace lightcap
