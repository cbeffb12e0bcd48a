// Debevec & Malik response recovery through OpenCV's photo module (host/probe/response_recovery.h).
#include "host/probe/response_recovery.h"

#include <opencv2/photo.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace lightcap::probe {
namespace {

constexpr int kBins = 32;  // of the middle exposure's green DN, 8 DN each
constexpr int kMid = 128;  // Debevec's normalisation (OpenCV pins g(128) = 0 too)

constexpr std::size_t kWindow = 5;  // exposures per sample (at 2 stops apart, 8 stops of the curve per sample)

// A sample: pixel (x, y) of a capture over the exposures start … start + W − 1 (in time order).
struct Sample {
  int capture = 0;
  int x = 0, y = 0;
  std::size_t start = 0;
};

}  // namespace

bool ResponseRecoveryOptions::Check(std::string* why) const {
  if (samples < 50 || samples > 2000) {
    *why = "samples must be in [50, 2000] (Debevec needs samples x (exposures - 1) > 255; the solve is dense), got " +
           std::to_string(samples);
    return false;
  }
  if (!(lambda > 0) || !std::isfinite(lambda)) {
    *why = "lambda (smoothness) must be > 0";
    return false;
  }
  return true;
}

RecoveredResponse RecoverResponseDebevec(const std::vector<std::vector<Exposure>>& captures,
                                         const ResponseRecoveryOptions& options) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument(why);
  if (captures.empty()) throw std::invalid_argument("no bracketed capture to recover the response from");
  const std::vector<Exposure>& first = captures.front();
  const std::size_t n = first.size();
  // The exposures in time order.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return first[a].time_s < first[b].time_s; });
  if (n < 2 || !(first[order.front()].time_s < first[order.back()].time_s))
    throw std::invalid_argument("a bracket needs at least 2 different exposure times to recover a response");
  for (std::size_t c = 0; c < captures.size(); ++c) {
    const std::vector<Exposure>& cap = captures[c];
    if (cap.size() != n)
      throw std::invalid_argument("capture " + std::to_string(c) + " has " + std::to_string(cap.size()) +
                                  " exposures, the first " + std::to_string(n) + " (all need the same bracket)");
    for (std::size_t k = 0; k < n; ++k) {
      if (std::abs(cap[k].time_s / first[k].time_s - 1) > 1e-6)
        throw std::invalid_argument("capture " + std::to_string(c) + " exposure " + std::to_string(k) + ": " +
                                    std::to_string(cap[k].time_s) + " s, the first capture's " +
                                    std::to_string(first[k].time_s) + " s (all need the same bracket)");
      if (cap[k].image.type() != CV_8UC3)
        throw std::invalid_argument("capture " + std::to_string(c) + " exposure " + std::to_string(k) +
                                    ": not an 8-bit RGB image (Debevec recovery is 8-bit; 16-bit/RAW is linear: "
                                    "use source linear_raw)");
      if (cap[k].image.size() != cap[0].image.size())
        throw std::invalid_argument("capture " + std::to_string(c) + " exposure " + std::to_string(k) +
                                    ": image size differs from the capture's first exposure");
    }
  }

  // Debevec's solve in OpenCV weights every observation, clipped (255) and black (0) ones too (hat weight 1 at the
  // ends), and a clipped value is only a lower bound: fitted, it bends the top of the curve up by stops. So a
  // sample is a window of W consecutive exposures (by time) in which the pixel is neither black nor clipped in any
  // channel. For a geometric bracket (equal ratios) a window starting at exposure s is the first window with the
  // pixel's exposure E scaled by t_s/t_0, which Debevec's free ln E absorbs, so windows may start anywhere and
  // OpenCV is given the first W times; otherwise every window starts at the one start with the most candidates.
  std::vector<double> log_t(n);
  for (std::size_t k = 0; k < n; ++k) log_t[k] = std::log(first[order[k]].time_s);
  const double mean_step = (log_t[n - 1] - log_t[0]) / static_cast<double>(n - 1);
  bool geometric = true;
  for (std::size_t k = 1; k < n; ++k) geometric = geometric && std::abs(log_t[k] - log_t[k - 1] - mean_step) < 2e-3;
  const std::size_t window = std::min<std::size_t>(n, kWindow);
  const std::size_t starts = n - window + 1;

  // Candidates on a grid (≈ 20000 pixels a capture), per window start, binned by the green DN of the window's
  // longest exposure (so that the top of the curve is sampled as densely as the rest).
  std::vector<std::vector<std::vector<Sample>>> bins(starts, std::vector<std::vector<Sample>>(kBins));
  std::vector<std::size_t> per_start(starts, 0);
  std::vector<char> ok(n);
  for (std::size_t c = 0; c < captures.size(); ++c) {
    const cv::Mat& ref = captures[c][0].image;
    const int stride = std::max(1, static_cast<int>(std::sqrt(ref.total() / 20000.0)));
    for (int y = stride / 2; y < ref.rows; y += stride) {
      for (int x = stride / 2; x < ref.cols; x += stride) {
        for (std::size_t k = 0; k < n; ++k) {
          const cv::Vec3b v = captures[c][order[k]].image.at<cv::Vec3b>(y, x);
          ok[k] = v[0] > 0 && v[1] > 0 && v[2] > 0 && v[0] < 255 && v[1] < 255 && v[2] < 255;
        }
        for (std::size_t s = 0, run = 0; s < n; ++s) {  // run: valid exposures ending at s
          run = ok[s] ? run + 1 : 0;
          if (run < window) continue;
          const std::size_t begin = s + 1 - window;
          const int dn = captures[c][order[s]].image.at<cv::Vec3b>(y, x)[1];
          bins[begin][static_cast<std::size_t>(dn * kBins / 256)].push_back({static_cast<int>(c), x, y, begin});
          ++per_start[begin];
        }
      }
    }
  }
  std::size_t only_start = 0;
  if (!geometric)
    only_start = static_cast<std::size_t>(std::max_element(per_start.begin(), per_start.end()) - per_start.begin());
  // Merge the allowed starts' bins, then evenly spaced picks inside each bin.
  std::vector<std::vector<Sample>> merged(kBins);
  for (std::size_t s = 0; s < starts; ++s) {
    if (!geometric && s != only_start) continue;
    for (int b = 0; b < kBins; ++b) merged[b].insert(merged[b].end(), bins[s][b].begin(), bins[s][b].end());
  }
  // Water-filling: every bin the same share, the share of a bin that runs out shared by the others.
  std::vector<std::size_t> take(kBins, 0);
  std::size_t remaining = static_cast<std::size_t>(options.samples);
  for (bool grew = true; remaining > 0 && grew;) {
    grew = false;
    std::size_t open = 0;
    for (int b = 0; b < kBins; ++b) open += take[b] < merged[b].size();
    if (open == 0) break;
    const std::size_t share = std::max<std::size_t>(1, remaining / open);
    for (int b = 0; b < kBins && remaining > 0; ++b) {
      const std::size_t add = std::min({share, merged[b].size() - take[b], remaining});
      take[b] += add;
      remaining -= add;
      grew = grew || add > 0;
    }
  }
  std::vector<Sample> picked;
  for (int b = 0; b < kBins; ++b)
    for (std::size_t i = 0; i < take[b]; ++i) picked.push_back(merged[b][i * merged[b].size() / take[b]]);
  if (picked.size() * (window - 1) <= 255)
    throw std::invalid_argument("only " + std::to_string(picked.size()) + " samples neither black nor clipped in " +
                                std::to_string(window) +
                                " consecutive exposures (Debevec needs samples x (exposures - 1) > 255): the "
                                "brackets see too few distinct, unclipped values");

  // One 1 × N strip per window position: OpenCV's grid sampling of a 1 × N image with N samples takes every pixel.
  const int count = static_cast<int>(picked.size());
  std::vector<cv::Mat> strips;
  std::vector<float> times;
  for (std::size_t j = 0; j < window; ++j) {
    cv::Mat strip(1, count, CV_8UC3);
    for (int i = 0; i < count; ++i) {
      const Sample& s = picked[static_cast<std::size_t>(i)];
      strip.at<cv::Vec3b>(0, i) =
          captures[static_cast<std::size_t>(s.capture)][order[s.start + j]].image.at<cv::Vec3b>(s.y, s.x);
    }
    strips.push_back(strip);
    times.push_back(static_cast<float>(first[order[(geometric ? 0 : only_start) + j]].time_s));
  }
  cv::Mat curve;  // 256 × 1 CV_32FC3: exp(g)
  cv::createCalibrateDebevec(count, static_cast<float>(options.lambda), false)->process(strips, curve, times);

  // g per channel relative to mid-grey, averaged.
  std::vector<double> g(256, 0.0);
  std::vector<std::array<double, 3>> gc(256);
  for (int z = 0; z < 256; ++z) {
    for (int c = 0; c < 3; ++c) {
      const double v = curve.at<cv::Vec3f>(z)[c], v0 = curve.at<cv::Vec3f>(kMid)[c];
      if (!(v > 0) || !(v0 > 0) || !std::isfinite(v) || !std::isfinite(v0))
        throw std::invalid_argument("Debevec's solve gave a non-finite or non-positive curve at DN " +
                                    std::to_string(z) + " (too few samples across the range?)");
      gc[static_cast<std::size_t>(z)][static_cast<std::size_t>(c)] = std::log(v / v0);
      g[static_cast<std::size_t>(z)] += std::log(v / v0) / 3.0;
    }
  }
  RecoveredResponse out;
  for (int z = 16; z <= 239; ++z)
    for (int c = 0; c < 3; ++c)
      out.channel_spread_stops = std::max(
          out.channel_spread_stops,
          std::abs(gc[static_cast<std::size_t>(z)][static_cast<std::size_t>(c)] - g[static_cast<std::size_t>(z)]) /
              std::log(2.0));

  std::vector<double> x(256);
  for (int z = 0; z < 256; ++z) x[static_cast<std::size_t>(z)] = std::exp(g[static_cast<std::size_t>(z)]);
  for (int z = kMid + 1; z < 256; ++z) x[z] = std::max(x[z], x[z - 1]);
  for (int z = kMid - 1; z >= 0; --z) x[z] = std::min(x[z], x[z + 1]);
  x[255] = x[254] + 0.5 * (x[254] - x[253]);
  const double clip = x[255];
  for (double& v : x) v = std::clamp(v / clip, 0.0, 1.0);
  x[0] = 0.0;

  out.table.max_dn = 255;
  out.table.gain = 1.0;
  out.table.exposure_of_dn = std::move(x);
  if (!out.table.Check(&why)) throw std::invalid_argument("recovered response: " + why);
  out.samples_used = count;
  out.exposures = static_cast<int>(n);
  out.window = static_cast<int>(window);
  out.geometric = geometric;
  out.captures = static_cast<int>(captures.size());
  return out;
}

}  // namespace lightcap::probe
