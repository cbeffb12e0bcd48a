// HDR merge of LDR brackets (docs/capture.md "HDR merge").
#include "host/probe/hdr_merge.h"

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lightcap::probe {
namespace {

template <typename Pixel>
void Merge(const std::vector<Exposure>& exposures, const ResponseTable& r, const std::vector<std::size_t>& order,
           HdrMerge* out) {
  const int rows = exposures[0].image.rows, cols = exposures[0].image.cols;
  const std::size_t shortest = order.front();
  std::vector<int> clipped_rows(rows, 0);
  // 1/q² per DN, q = the response table's step around z in x (the quantisation interval a DN stands for).
  std::vector<double> inv_q2(r.max_dn + 1, 0.0);
  for (int z = 1; z < r.max_dn; ++z) {
    const double q = z + 1 < r.max_dn ? 0.5 * (r.exposure_of_dn[z + 1] - r.exposure_of_dn[z - 1])
                                      : r.exposure_of_dn[z] - r.exposure_of_dn[z - 1];
    inv_q2[z] = q > 0 ? 1.0 / (q * q) : 0.0;
  }
  cv::parallel_for_(cv::Range(0, rows), [&](const cv::Range& range) {
    std::vector<const Pixel*> in(exposures.size());
    for (int y = range.start; y < range.end; ++y) {
      for (std::size_t k = 0; k < exposures.size(); ++k) in[k] = exposures[k].image.ptr<Pixel>(y);
      float* dst = out->radiance.ptr<float>(y);
      uint8_t* sat = out->saturated.ptr<uint8_t>(y);
      for (int i = 0; i < cols * 3; ++i) {
        double sum = 0.0, weight = 0.0;
        bool all_clipped = true, all_black = true;
        for (std::size_t k = 0; k < exposures.size(); ++k) {
          const int z = in[k][i];
          all_clipped = all_clipped && z >= r.max_dn;
          all_black = all_black && z == 0;
          if (z <= 0 || z >= r.max_dn) continue;
          const double t = exposures[k].time_s;
          const double w = inv_q2[z] * t * t;
          sum += w * r.exposure_of_dn[z] / (r.gain * t);
          weight += w;
        }
        double value = 0.0;
        if (weight > 0) {
          value = sum / weight;
        } else if (all_clipped) {
          value = r.exposure_of_dn[r.max_dn] / (r.gain * exposures[shortest].time_s);
          ++clipped_rows[y];
        } else if (!all_black) {
          // Only black and clipped values (a pixel that jumps from 0 to the clip between two exposures: too few
          // brackets); the clip's lower bound of the shortest exposure that clips.
          for (const std::size_t k : order)
            if (in[k][i] >= r.max_dn) {
              value = r.exposure_of_dn[r.max_dn] / (r.gain * exposures[k].time_s);
              break;
            }
        }
        dst[i] = static_cast<float>(value);
        if (in[shortest][i] >= r.max_dn) sat[i / 3] = 255;
      }
    }
  });
  for (const int c : clipped_rows) out->clipped_everywhere += c;
}

}  // namespace

bool ResponseTable::Check(std::string* why) const {
  const auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (max_dn < 1 || max_dn > 65535) return fail("max_dn must be in [1, 65535]");
  if (exposure_of_dn.size() != static_cast<std::size_t>(max_dn) + 1)
    return fail("exposure_of_dn has " + std::to_string(exposure_of_dn.size()) + " values, expected max_dn + 1 = " +
                std::to_string(max_dn + 1));
  for (int z = 0; z <= max_dn; ++z) {
    const double x = exposure_of_dn[z];
    if (!(x >= 0 && x <= 1)) return fail("exposure_of_dn[" + std::to_string(z) + "] is not in [0, 1]");
    if (z > 0 && x < exposure_of_dn[z - 1]) return fail("exposure_of_dn decreases at " + std::to_string(z));
  }
  if (!(gain > 0) || !std::isfinite(gain)) return fail("gain must be > 0");
  return true;
}

ResponseTable LinearResponse(int bits, double gain) {
  if (bits < 1 || bits > 16) throw std::invalid_argument("LinearResponse: bits must be in [1, 16]");
  ResponseTable r;
  r.max_dn = (1 << bits) - 1;
  r.gain = gain;
  r.exposure_of_dn.resize(r.max_dn + 1);
  for (int z = 0; z <= r.max_dn; ++z) r.exposure_of_dn[z] = static_cast<double>(z) / r.max_dn;
  // DN max_dn is every x ≥ (max_dn − ½)/max_dn (rounding to nearest): that is the clip's lower bound.
  r.exposure_of_dn[r.max_dn] = (r.max_dn - 0.5) / r.max_dn;
  return r;
}

HdrMerge MergeBrackets(const std::vector<Exposure>& exposures, const ResponseTable& response) {
  std::string why;
  if (!response.Check(&why)) throw std::invalid_argument("HDR merge: response: " + why);
  if (exposures.empty()) throw std::invalid_argument("HDR merge: no exposure");
  const cv::Mat& first = exposures[0].image;
  const int type = first.type();
  if (type != CV_8UC3 && type != CV_16UC3)
    throw std::invalid_argument("HDR merge: exposure 0 is not an 8- or 16-bit 3-channel image");
  if (type == CV_8UC3 && response.max_dn > 255)
    throw std::invalid_argument("HDR merge: 8-bit exposures with a response of max_dn " +
                                std::to_string(response.max_dn));
  for (std::size_t k = 0; k < exposures.size(); ++k) {
    if (exposures[k].image.type() != type || exposures[k].image.size() != first.size())
      throw std::invalid_argument("HDR merge: exposure " + std::to_string(k) + " differs in size or type from exposure 0");
    if (!(exposures[k].time_s > 0) || !std::isfinite(exposures[k].time_s))
      throw std::invalid_argument("HDR merge: exposure " + std::to_string(k) + " has a non-positive time");
  }
  std::vector<std::size_t> order(exposures.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return exposures[a].time_s < exposures[b].time_s; });
  HdrMerge out;
  out.radiance.create(first.size(), CV_32FC3);
  out.saturated = cv::Mat::zeros(first.size(), CV_8UC1);
  if (type == CV_8UC3)
    Merge<uint8_t>(exposures, response, order, &out);
  else
    Merge<uint16_t>(exposures, response, order, &out);
  return out;
}

}  // namespace lightcap::probe
