// Exposing linear radiance into clipped, quantised LDR brackets through a tabulated response curve.
#include "sim/render/bracket.h"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "sim/render/srgb.h"

namespace lightcap::sim {
namespace {

// Quantiser of one response: thresholds plus a bucket table over x ∈ [0, 1) that gives the DN at each
// bucket's start, so a lookup costs one table read and a few comparisons.
struct Quantiser {
  std::vector<double> thresholds;  // f⁻¹((k + ½)/max), k = 0 … max − 1
  std::vector<uint16_t> bucket_dn;
  int max_dn = 255;
  int buckets = 1 << 16;

  explicit Quantiser(const CameraResponse& r) : max_dn(r.MaxDn()), buckets(r.bits > 8 ? 1 << 20 : 1 << 16) {
    thresholds.resize(max_dn);
    for (int k = 0; k < max_dn; ++k) thresholds[k] = ResponseDecode(r, (k + 0.5) / max_dn);
    bucket_dn.resize(buckets);
    int dn = 0;
    for (int b = 0; b < buckets; ++b) {
      const double x = static_cast<double>(b) / buckets;
      while (dn < max_dn && x >= thresholds[dn]) ++dn;
      bucket_dn[b] = static_cast<uint16_t>(dn);
    }
  }
  int Dn(double x) const {
    if (!(x > 0)) return 0;
    if (x >= 1.0) return max_dn;
    int dn = bucket_dn[static_cast<int>(x * buckets)];
    while (dn < max_dn && x >= thresholds[dn]) ++dn;
    return dn;
  }
};

template <typename Out>
void Expose(const cv::Mat& radiance, double scale, const Quantiser& q, const SensorNoise& noise, uint64_t seed, cv::Mat* out) {
  const bool add_noise = !noise.IsZero();
  const double max_dn = q.max_dn;
  cv::parallel_for_(cv::Range(0, radiance.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* in = radiance.ptr<float>(y);
      Out* dst = out->ptr<Out>(y);
      Rng rng = Rng::ForStream(seed, static_cast<uint64_t>(y));
      const int n = radiance.cols * 3;
      for (int k = 0; k < n; ++k) {
        double x = scale * in[k];
        if (add_noise) x += noise.Sigma(x * max_dn) / max_dn * rng.Normal();
        dst[k] = static_cast<Out>(q.Dn(x));
      }
    }
  });
}

}  // namespace

bool CameraResponse::Check(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why != nullptr) *why = text;
    return false;
  };
  if (bits < 8 || bits > 16) return fail("bits must be in [8, 16], got " + std::to_string(bits));
  if (!(gain > 0) || !std::isfinite(gain)) return fail("gain must be finite and > 0");
  if (curve == ResponseCurve::kGamma && (!(gamma > 0) || !std::isfinite(gamma))) return fail("gamma must be finite and > 0");
  return true;
}

double ResponseEncode(const CameraResponse& response, double x) {
  x = std::clamp(x, 0.0, 1.0);
  switch (response.curve) {
    case ResponseCurve::kLinear: return x;
    case ResponseCurve::kGamma: return std::pow(x, 1.0 / response.gamma);
    case ResponseCurve::kSrgb: return SrgbEncode(x);
  }
  return x;
}

double ResponseDecode(const CameraResponse& response, double encoded) {
  encoded = std::clamp(encoded, 0.0, 1.0);
  switch (response.curve) {
    case ResponseCurve::kLinear: return encoded;
    case ResponseCurve::kGamma: return std::pow(encoded, response.gamma);
    case ResponseCurve::kSrgb: return SrgbDecode(encoded);
  }
  return encoded;
}

void ExposureIntervalOfDn(const CameraResponse& response, int dn, double* x_lo, double* x_hi) {
  const int max_dn = response.MaxDn();
  dn = std::clamp(dn, 0, max_dn);
  *x_lo = dn == 0 ? 0.0 : ResponseDecode(response, (dn - 0.5) / max_dn);
  *x_hi = dn == max_dn ? std::numeric_limits<double>::infinity() : ResponseDecode(response, (dn + 0.5) / max_dn);
}

double ExposureOfDn(const CameraResponse& response, int dn) {
  return ResponseDecode(response, static_cast<double>(std::clamp(dn, 0, response.MaxDn())) / response.MaxDn());
}

double RadianceOfDn(const CameraResponse& response, int dn, double exposure_time_s) {
  return ExposureOfDn(response, dn) / (response.gain * exposure_time_s);
}

cv::Mat ExposeBracket(const cv::Mat& radiance, double exposure_time_s, const CameraResponse& response,
                      const SensorNoise& noise, uint64_t seed) {
  std::string why;
  if (!response.Check(&why)) throw std::invalid_argument("ExposeBracket: response: " + why);
  if (!(exposure_time_s > 0) || !std::isfinite(exposure_time_s)) {
    throw std::invalid_argument("ExposeBracket: exposure_time_s must be finite and > 0");
  }
  if (radiance.type() != CV_32FC3) throw std::invalid_argument("ExposeBracket: radiance must be CV_32FC3");
  // One quantiser per distinct response, kept for the process: building one costs ~1 ms (8-bit) to 10 ms.
  static thread_local std::unique_ptr<Quantiser> cached;
  static thread_local CameraResponse cached_for;
  if (!cached || cached_for.curve != response.curve || cached_for.gamma != response.gamma ||
      cached_for.bits != response.bits) {
    cached = std::make_unique<Quantiser>(response);
    cached_for = response;
  }
  const double scale = response.gain * exposure_time_s;
  cv::Mat out(radiance.rows, radiance.cols, response.bits == 8 ? CV_8UC3 : CV_16UC3);
  if (response.bits == 8) {
    Expose<uint8_t>(radiance, scale, *cached, noise, seed, &out);
  } else {
    Expose<uint16_t>(radiance, scale, *cached, noise, seed, &out);
  }
  return out;
}

}  // namespace lightcap::sim
