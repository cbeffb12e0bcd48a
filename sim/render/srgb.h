// The sRGB transfer curve (IEC 61966-2-1) used as the output encoding of rendered 8-bit images.
#pragma once

#include <cmath>

namespace lightcap::sim {

// Linear value in [0, 1] → sRGB-encoded value in [0, 1] (IEC 61966-2-1):
//   12.92·x for x ≤ 0.0031308, else 1.055·x^(1/2.4) − 0.055.  Values outside [0, 1] are clamped.
inline double SrgbEncode(double linear) {
  if (!(linear > 0.0)) return 0.0;
  if (linear >= 1.0) return 1.0;
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

// The inverse: sRGB-encoded value in [0, 1] → linear; clamped to [0, 1].
inline double SrgbDecode(double encoded) {
  if (!(encoded > 0.0)) return 0.0;
  if (encoded >= 1.0) return 1.0;
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

}  // namespace lightcap::sim
