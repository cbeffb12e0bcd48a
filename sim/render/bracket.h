// LDR exposure brackets from a linear HDR image: a known camera response curve with hard clipping (issue 9).
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <string>

#include "sim/render/sensor_noise.h"

namespace lightcap::sim {

// The curve f: relative exposure x ∈ [0, 1] → encoded value ∈ [0, 1].
enum class ResponseCurve {
  kLinear,  // f(x) = x (a linear RAW-like output)
  kGamma,   // f(x) = x^(1/gamma)
  kSrgb,    // IEC 61966-2-1 (srgb.h): what an in-camera JPEG approximately does
};

// A camera's radiometric response: a pixel of linear radiance L exposed for t seconds gets the relative
// exposure x = gain·L·t (x = 1 is the sensor's saturation), then DN = round(MaxDn()·f(min(x, 1))) — precisely,
// DN = the number of thresholds f⁻¹((k + ½)/MaxDn()), k = 0 … MaxDn() − 1, at or below x — so every x ≥ 1 gives
// MaxDn() (hard clipping), and so does every x above the last threshold: a merge must treat DN = MaxDn() as
// clipped.
struct CameraResponse {
  ResponseCurve curve = ResponseCurve::kSrgb;
  double gamma = 2.2;  // kGamma only; > 0
  double gain = 1.0;   // 1/(radiance·second) at saturation; > 0
  int bits = 8;        // 8 → CV_8UC3; 9…16 → CV_16UC3 with MaxDn() = 2^bits − 1

  int MaxDn() const { return (1 << bits) - 1; }
  // True when usable; otherwise false and *why (if not null) names the field.
  bool Check(std::string* why) const;
};

// f and f⁻¹ of the response, on [0, 1] (clamped).
double ResponseEncode(const CameraResponse& response, double x);
double ResponseDecode(const CameraResponse& response, double encoded);

// The relative exposures that quantise to `dn`: [*x_lo, *x_hi) (x_hi = +∞ for MaxDn(), x_lo = 0 for 0), and
// the representative the inverse response returns, f⁻¹(dn/MaxDn()).
void ExposureIntervalOfDn(const CameraResponse& response, int dn, double* x_lo, double* x_hi);
double ExposureOfDn(const CameraResponse& response, int dn);
// Inverse response: the radiance that DN `dn` stands for after exposure_time_s, ExposureOfDn/(gain·t).
double RadianceOfDn(const CameraResponse& response, int dn, double exposure_time_s);

// Exposes a linear HDR image (CV_32FC3, any channel order, kept) for exposure_time_s seconds through the
// response: per channel x = gain·L·t, plus sensor noise in linear DN (x·MaxDn(); SensorNoise σ² =
// read_sigma² + shot_gain·x·MaxDn()) added before the clipping, so clipped pixels are exactly MaxDn();
// negative x → 0. Returns CV_8UC3 (bits = 8) or CV_16UC3. Deterministic for a seed (row y: stream y). Throws
// std::invalid_argument for a bad response (Check), a non-positive exposure time or another image type.
cv::Mat ExposeBracket(const cv::Mat& radiance, double exposure_time_s, const CameraResponse& response,
                      const SensorNoise& noise = {}, uint64_t seed = 0);

}  // namespace lightcap::sim
