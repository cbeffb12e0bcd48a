// Marker detector: chroma-table block classification, run-length union-find components, coverage refinement.
#include "edge/detect/marker_detector.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace lightcap::edge {
namespace {

// Blocks around a component's bounding box that its refinement looks at: 1 block of partly covered outer boundary,
// 1 block of background ring, 1 more so that the ring is complete where the box is not round.
constexpr int kWindowMargin = 3;
// Coverage weights of boundary blocks are limited to the range their luma and chroma parts can reach, widened by
// this margin: noise may push a weight past its range and is left there (clamping at 0 and 1 would turn zero-mean
// noise into a bias), but a block of some other colour must not count as several blocks.
constexpr double kWeightMargin = 0.5;
// Variance of one quantised chroma code (uniform on ±0.5): the noise floor of a noise-free frame's coverages.
constexpr double kQuantisationVariance = 1.0 / 12.0;

bool Fail(std::string* why, std::string text) {
  if (why != nullptr) *why = std::move(text);
  return false;
}

int Find(std::vector<MarkerDetector::Run>& runs, int a) {
  while (runs[a].parent != a) {
    runs[a].parent = runs[runs[a].parent].parent;
    a = runs[a].parent;
  }
  return a;
}

void Union(std::vector<MarkerDetector::Run>& runs, int a, int b) {
  a = Find(runs, a);
  b = Find(runs, b);
  if (a < b) runs[b].parent = a;
  if (b < a) runs[a].parent = b;
}

// Chroma access of the two YUV layouts (the BGR path converts to NV12 first).
struct Nv12Chroma {
  const uint8_t* row;
  uint8_t cb(int i) const { return row[2 * i]; }
  uint8_t cr(int i) const { return row[2 * i + 1]; }
  // Whether all 16 blocks from i0 have |C − 128| < grey radius: max of (C − base) mod 256 ≤ limit.
  bool Grey16(int i0, uint8_t base, uint8_t limit) const {
    const uint8_t* p = row + 2 * i0;
    uint8_t m = 0;
    for (int k = 0; k < 32; ++k) m = std::max<uint8_t>(m, static_cast<uint8_t>(p[k] - base));
    return m <= limit;
  }
};
struct I420Chroma {
  const uint8_t* u;
  const uint8_t* v;
  uint8_t cb(int i) const { return u[i]; }
  uint8_t cr(int i) const { return v[i]; }
  bool Grey16(int i0, uint8_t base, uint8_t limit) const {
    uint8_t m = 0;
    for (int k = 0; k < 16; ++k) m = std::max<uint8_t>(m, static_cast<uint8_t>(u[i0 + k] - base));
    for (int k = 0; k < 16; ++k) m = std::max<uint8_t>(m, static_cast<uint8_t>(v[i0 + k] - base));
    return m <= limit;
  }
};

// One block row: classify, run-length encode, join with the previous row's runs [prev_begin, prev_end).
template <typename Chroma>
void ScanRow(const ChromaClassTable& table, const Chroma& chroma, const uint8_t* y0, const uint8_t* y1, int j,
             int cw, int prev_begin, int prev_end, std::vector<MarkerDetector::Run>* runs) {
  const int r = table.grey_radius();
  const bool skip_grey = r >= 2;
  const uint8_t base = static_cast<uint8_t>(128 - r + 1), limit = static_cast<uint8_t>(2 * r - 2);
  int p = prev_begin;
  int open_cls = 0, open_x0 = 0;
  const auto close = [&](int x_end) {
    if (open_cls == 0) return;
    const int x0 = open_x0, x1 = x_end - 1;
    const int idx = static_cast<int>(runs->size());
    runs->push_back({j, x0, x1, idx, open_cls});
    while (p < prev_end && (*runs)[p].x1 < x0 - 1) ++p;
    for (int q = p; q < prev_end && (*runs)[q].x0 <= x1 + 1; ++q) {
      if ((*runs)[q].cls == open_cls) Union(*runs, q, idx);
    }
    open_cls = 0;
  };
  for (int i0 = 0; i0 < cw; i0 += 16) {
    const int n = std::min(16, cw - i0);
    if (skip_grey && n == 16 && chroma.Grey16(i0, base, limit)) {
      close(i0);
      continue;
    }
    for (int i = i0; i < i0 + n; ++i) {
      const uint32_t e = table.Entry(static_cast<uint16_t>(chroma.cb(i) | (chroma.cr(i) << 8)));
      int cls = 0;
      if ((e & 0xff) != 0) {
        const int s = y0[2 * i] + y0[2 * i + 1] + y1[2 * i] + y1[2 * i + 1];
        if (s >= static_cast<int>((e >> 8) & 0x7ff) && s <= static_cast<int>(e >> 19)) cls = static_cast<int>(e & 0xff);
      }
      if (cls != open_cls) {
        close(i);
        open_cls = cls;
        open_x0 = i;
      }
    }
  }
  close(cw);
}

double Median(std::vector<double>* v) {
  if (v->empty()) return 0.0;
  const std::size_t mid = v->size() / 2;
  std::nth_element(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(mid), v->end());
  return (*v)[mid];
}

}  // namespace

double MarkerDetector::ModelSigmaPx(ChromaSiting siting, double diameter_px) {
  // Noise-free RMS error per axis at 15 and at 40 px (the mean diameters of the 10-20 and 30-50 px bins),
  // tests/edge/detect_siting_test.cc (24 frames × 10 spheres, seed 11), worst subsampling of each siting.
  double at15 = 0.014, at40 = 0.021;                                   // centre: 2 × 2 mean, JPEG, BGR
  if (siting == ChromaSiting::kLeft) at15 = 0.016, at40 = 0.029;     // MPEG-2 left, ISP low-pass
  if (siting == ChromaSiting::kTopLeft) at15 = 0.069, at40 = 0.055;  // point-sampled chroma: aliasing
  const double d = std::clamp(diameter_px, 10.0, 50.0);
  return at15 + (at40 - at15) * (d - 15.0) / 25.0;
}

bool MarkerDetectorOptions::Check(std::string* why) const {
  if (!(min_area_px >= 0.0)) return Fail(why, "min_area_px: " + std::to_string(min_area_px) + " is below 0");
  if (!(max_area_px >= min_area_px)) {
    return Fail(why, "max_area_px: " + std::to_string(max_area_px) + " is below min_area_px " +
                         std::to_string(min_area_px));
  }
  if (!(min_quality >= 0.0 && min_quality <= 1.0)) {
    return Fail(why, "min_quality: " + std::to_string(min_quality) + " is outside [0, 1]");
  }
  if (max_candidates < 1) return Fail(why, "max_candidates: " + std::to_string(max_candidates) + " is below 1");
  return true;
}

std::optional<MarkerDetector> MarkerDetector::Create(const std::vector<MarkerColorClass>& classes,
                                                     const MarkerDetectorOptions& options, std::string* why) {
  if (!options.Check(why)) return std::nullopt;
  std::optional<ChromaClassTable> table = ChromaClassTable::Build(classes, options.matrix, why);
  if (!table) return std::nullopt;
  return MarkerDetector(std::move(*table), options);
}

bool MarkerDetector::SetThresholds(double min_area_px, double max_area_px, double min_quality, std::string* why) {
  MarkerDetectorOptions o = options_;
  o.min_area_px = min_area_px;
  o.max_area_px = max_area_px;
  o.min_quality = min_quality;
  if (!o.Check(why)) return false;
  options_ = o;
  return true;
}

void MarkerDetector::Scan(const FrameView& f) {
  runs_.clear();
  const int cw = f.width / 2, ch = f.height / 2;
  int prev_begin = 0, prev_end = 0;
  for (int j = 0; j < ch; ++j) {
    const uint8_t* y0 = f.plane[0] + f.stride[0] * (2 * static_cast<std::size_t>(j));
    const uint8_t* y1 = y0 + f.stride[0];
    const int row_begin = static_cast<int>(runs_.size());
    if (f.format == PixelFormat::kNv12) {
      ScanRow(table_, Nv12Chroma{f.plane[1] + f.stride[1] * j}, y0, y1, j, cw, prev_begin, prev_end, &runs_);
    } else {
      ScanRow(table_, I420Chroma{f.plane[1] + f.stride[1] * j, f.plane[2] + f.stride[2] * j}, y0, y1, j, cw,
              prev_begin, prev_end, &runs_);
    }
    prev_begin = row_begin;
    prev_end = static_cast<int>(runs_.size());
  }
}

bool MarkerDetector::Detect(const FrameView& frame, std::vector<MarkerDetection>* out, std::string* why) {
  out->clear();
  stats_ = MarkerDetectorStats{};
  if (!CheckFrameView(frame, why)) return false;
  FrameView yuv = frame;
  if (frame.format == PixelFormat::kBgr) {
    const std::size_t n = static_cast<std::size_t>(frame.width) * frame.height;
    nv12_.resize(n * 3 / 2);
    ConvertBgrToNv12(frame, options_.matrix, nv12_.data());
    if (!MakeFrameView(PixelFormat::kNv12, nv12_.data(), nv12_.size(), frame.width, frame.height, 0, &yuv, why)) {
      return false;
    }
  }
  Scan(yuv);
  stats_.runs = static_cast<int>(runs_.size());

  // Components: a run's root is the smallest run index of its set, so roots come before their members.
  const int num_runs = static_cast<int>(runs_.size());
  run_order_.assign(static_cast<std::size_t>(num_runs) * 2, 0);
  int* comp_of = run_order_.data() + num_runs;
  components_.clear();
  for (int i = 0; i < num_runs; ++i) {
    const int root = Find(runs_, i);
    const Run& r = runs_[i];
    if (root == i) {
      comp_of[i] = static_cast<int>(components_.size());
      Component c;
      c.x0 = r.x0, c.x1 = r.x1, c.y0 = c.y1 = r.y;
      c.cls = r.cls;
      c.root = i;
      components_.push_back(c);
    } else {
      comp_of[i] = comp_of[root];
    }
    Component& c = components_[comp_of[i]];
    const double len = r.x1 - r.x0 + 1;
    c.n += len;
    c.sx += len * 0.5 * (r.x0 + r.x1);
    c.sy += len * r.y;
    c.x0 = std::min(c.x0, r.x0), c.x1 = std::max(c.x1, r.x1);
    c.y0 = std::min(c.y0, r.y), c.y1 = std::max(c.y1, r.y);
  }
  stats_.components = static_cast<int>(components_.size());
  // Runs grouped by component (counting sort): component k's runs are run_order_[start[k] .. start[k + 1]).
  std::vector<int> start(components_.size() + 1, 0);
  for (int i = 0; i < num_runs; ++i) ++start[comp_of[i] + 1];
  for (std::size_t k = 0; k < components_.size(); ++k) start[k + 1] += start[k];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int i = 0; i < num_runs; ++i) run_order_[fill[comp_of[i]]++] = i;
  }

  // Size filter on blocks (4 px² each), loose: the core of a disc is its area to within its boundary blocks.
  std::vector<int> candidates;
  for (std::size_t k = 0; k < components_.size(); ++k) {
    const double area = 4.0 * components_[k].n;
    if (area < 0.25 * options_.min_area_px) {
      ++stats_.rejects.too_small;
    } else if (area > 4.0 * options_.max_area_px + 16.0) {
      ++stats_.rejects.too_large;
    } else {
      candidates.push_back(static_cast<int>(k));
    }
  }
  if (static_cast<int>(candidates.size()) > options_.max_candidates) {
    std::nth_element(candidates.begin(), candidates.begin() + options_.max_candidates, candidates.end(),
                     [&](int a, int b) { return components_[a].n > components_[b].n; });
    stats_.rejects.over_limit = static_cast<int>(candidates.size()) - options_.max_candidates;
    candidates.resize(static_cast<std::size_t>(options_.max_candidates));
  }
  stats_.candidates = static_cast<int>(candidates.size());
  for (const int k : candidates) {
    MarkerDetection d;
    if (Refine(yuv, components_[k], start[k], start[k + 1], &d)) out->push_back(d);
  }
  std::sort(out->begin(), out->end(), [](const MarkerDetection& a, const MarkerDetection& b) {
    if (a.color_class != b.color_class) return a.color_class < b.color_class;
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
  return true;
}

bool MarkerDetector::Refine(const FrameView& f, const Component& c, int first_run, int end_run, MarkerDetection* out) {
  const int cw = f.width / 2, ch = f.height / 2;
  if (c.x0 == 0 || c.y0 == 0 || c.x1 == cw - 1 || c.y1 == ch - 1) {
    ++stats_.rejects.at_border;
    return false;
  }
  const int wx0 = std::max(0, c.x0 - kWindowMargin), wx1 = std::min(cw - 1, c.x1 + kWindowMargin);
  const int wy0 = std::max(0, c.y0 - kWindowMargin), wy1 = std::min(ch - 1, c.y1 + kWindowMargin);
  const int ww = wx1 - wx0 + 1, wh = wy1 - wy0 + 1;
  const std::size_t nw = static_cast<std::size_t>(ww) * wh;
  // Per window block, kChannels values: Cb, Cr (relative to 128), mean luma (Y − offset), the variance of its 4
  // luma samples, its luma's first moments Σ Y·(x − x_b), Σ Y·(y − y_b) about the block centre. Then its kind:
  // 0 other, 1 core, 2 interior core, 3 foreign (coloured, not this component), 4 outer boundary, 5 background ring.
  window_.assign(nw * (kChannels + 1), 0.0f);
  float* kind = window_.data() + nw * kChannels;
  const auto chan = [&](int k, std::size_t b) -> float& { return window_[nw * k + b]; };
  const auto at = [ww](int i, int j) { return static_cast<std::size_t>(j) * ww + i; };
  const float luma_offset = static_cast<float>(CoefficientsOf(options_.matrix).y_offset);
  for (int j = 0; j < wh; ++j) {
    const int by = wy0 + j;
    const uint8_t* y0 = f.plane[0] + f.stride[0] * (2 * static_cast<std::size_t>(by));
    const uint8_t* y1 = y0 + f.stride[0];
    for (int i = 0; i < ww; ++i) {
      const int bx = wx0 + i;
      uint8_t cb, cr;
      if (f.format == PixelFormat::kNv12) {
        cb = f.plane[1][f.stride[1] * by + 2 * bx];
        cr = f.plane[1][f.stride[1] * by + 2 * bx + 1];
      } else {
        cb = f.plane[1][f.stride[1] * by + bx];
        cr = f.plane[2][f.stride[2] * by + bx];
      }
      const int s = y0[2 * bx] + y0[2 * bx + 1] + y1[2 * bx] + y1[2 * bx + 1];
      const std::size_t b = at(i, j);
      chan(0, b) = cb - 128.0f;
      chan(1, b) = cr - 128.0f;
      chan(2, b) = 0.25f * s - luma_offset;
      const float m = 0.25f * s;
      const float q[4] = {y0[2 * bx] - m, y0[2 * bx + 1] - m, y1[2 * bx] - m, y1[2 * bx + 1] - m};
      // A pixel's luma variance from the block's checkerboard component (q₀ + q₃ − q₁ − q₂)/2: unbiased for white
      // noise (4 × ¼ σ²) and blind to any linear gradient across the block — the 4-sample variance also held the
      // shading's gradient, which inflated a small sphere's interior variance ~14× (measured: 19.8 vs 1.43 code²).
      const float checker = 0.5f * (q[0] + q[3] - q[1] - q[2]);
      chan(3, b) = checker * checker;
      chan(4, b) = 0.5f * (q[1] + q[3] - q[0] - q[2]);
      chan(5, b) = 0.5f * (q[2] + q[3] - q[0] - q[1]);
      if (table_.Classify(cb, cr, s) != 0) kind[b] = 3;  // coloured; this component's core is painted over next
    }
  }
  for (int k = first_run; k < end_run; ++k) {
    const Run& r = runs_[run_order_[k]];
    for (int x = r.x0; x <= r.x1; ++x) kind[at(x - wx0, r.y - wy0)] = 1;
  }
  const auto count_around = [&](int i, int j, int radius, float k0, float k1) {
    int n = 0;
    for (int dj = -radius; dj <= radius; ++dj) {
      for (int di = -radius; di <= radius; ++di) {
        const int ii = i + di, jj = j + dj;
        if (ii < 0 || jj < 0 || ii >= ww || jj >= wh) continue;
        const float kk = kind[at(ii, jj)];
        n += kk >= k0 && kk <= k1;
      }
    }
    return n;
  };
  // Interior core: all 8 neighbours core. Outer boundary: not coloured, next to the core. Ring: 2 blocks out.
  for (int j = 0; j < wh; ++j) {
    for (int i = 0; i < ww; ++i) {
      if (kind[at(i, j)] == 1 && count_around(i, j, 1, 1, 2) == 9) kind[at(i, j)] = 2;
    }
  }
  for (int j = 0; j < wh; ++j) {
    for (int i = 0; i < ww; ++i) {
      if (kind[at(i, j)] == 0 && count_around(i, j, 1, 1, 2) > 0) kind[at(i, j)] = 4;
    }
  }
  for (int j = 0; j < wh; ++j) {
    for (int i = 0; i < ww; ++i) {
      if (kind[at(i, j)] == 0 && count_around(i, j, 1, 4, 4) > 0) kind[at(i, j)] = 5;
    }
  }
  // Coverage c of a boundary block: with p the chroma projected on the marker's direction e, L the luma (Y − offset),
  // P the block, M the marker and G the background, mixing gives p_P = c·p_M + (1 − c)·p_G and
  // L_P = c·L_M + (1 − c)·L_G. The marker's shading scales p_M and L_M together (κ = p_M / L_M is nearly the same
  // on its lit and its dark side: the transfer curve is close to a power law), so
  //   c = 1 − (L_P − p_P/κ) / (L_G − p_G/κ),
  // with κ from the interior blocks and p_G, L_G from the background ring near the block: no reference to the
  // marker's local brightness, which changes fast at the limb of a shaded sphere (docs/edge.md "Accuracy").
  int num_interior = 0, num_core = 0;
  for (std::size_t b = 0; b < nw; ++b) num_interior += kind[b] == 2, num_core += kind[b] == 1 || kind[b] == 2;
  std::vector<double>& values = scratch_;
  // Luma variance of one pixel in the background and in the marker (shot noise differs), from the 4 samples of
  // the ring's and of the interior's blocks.
  double ring_luma_var = 0, marker_luma_var = 0;
  int num_ring = 0;
  for (std::size_t b = 0; b < nw; ++b) {
    if (kind[b] == 5) ring_luma_var += chan(3, b), ++num_ring;
    if (kind[b] == 2 || (num_interior == 0 && kind[b] == 1)) marker_luma_var += chan(3, b);
  }
  if (num_ring == 0) {
    ++stats_.rejects.at_border;
    return false;
  }
  ring_luma_var /= num_ring;
  marker_luma_var /= num_interior > 0 ? num_interior : num_core;
  double bg[2], mk[2] = {0, 0}, ml = 0;
  for (int k = 0; k < 2; ++k) {
    values.clear();
    for (std::size_t b = 0; b < nw; ++b) {
      if (kind[b] == 5) values.push_back(chan(k, b));
    }
    bg[k] = Median(&values);
  }
  for (std::size_t b = 0; b < nw; ++b) {
    if (kind[b] == 2 || (num_interior == 0 && kind[b] == 1)) mk[0] += chan(0, b), mk[1] += chan(1, b), ml += chan(2, b);
  }
  const double n_marker = num_interior > 0 ? num_interior : num_core;
  const double du = mk[0] / n_marker - bg[0], dv = mk[1] / n_marker - bg[1], norm = std::hypot(du, dv);
  if (!(norm > 1.0) || !(ml > 0)) {  // no colour contrast to the surround: not a marker
    ++stats_.rejects.low_quality;
    return false;
  }
  const double e[2] = {du / norm, dv / norm};
  const double kappa = (mk[0] * e[0] + mk[1] * e[1]) / ml;
  const double mk_proj = (mk[0] * e[0] + mk[1] * e[1]) / n_marker;  // the marker's mean projected chroma
  const auto proj = [&](std::size_t b) { return chan(0, b) * e[0] + chan(1, b) * e[1]; };
  // Noise of q = L − p/κ of one block. The sensor's noise is independent per R', G', B' channel (variance σ²), so
  // with a_Y, a_Cb, a_Cr the rows of the Y'CbCr matrix (codes per DN) and a_q = a_Y − (e₀·a_Cb + e₁·a_Cr)/κ, a pixel's
  // q has variance |a_q|²·σ² and its luma |a_Y|²·σ²: Var(q_block) = (|a_q|² / |a_Y|²)·Var(Y_pixel) / 4, plus the
  // quantisation of the block's chroma (1/12 code², divided by κ²). Var(Y_pixel) comes from the 4 samples of each
  // block, the ring's for the background and the interior's for the marker, mixed by the block's coverage.
  const YuvCoefficients yc = CoefficientsOf(options_.matrix);
  const double kg = 1.0 - yc.kr - yc.kb, ys = yc.y_scale / 255.0, cs = yc.c_scale / 255.0;
  const double cb_k = cs / (2.0 * (1.0 - yc.kb)), cr_k = cs / (2.0 * (1.0 - yc.kr));
  const double a_y[3] = {ys * yc.kr, ys * kg, ys * yc.kb};  // R, G, B
  const double a_cb[3] = {-cb_k * yc.kr, -cb_k * kg, cb_k * (1.0 - yc.kb)};
  const double a_cr[3] = {cr_k * (1.0 - yc.kr), -cr_k * kg, -cr_k * yc.kb};
  // A chroma sample is a filter h over the full-resolution chroma; its noise variance is Σh² times a pixel's and
  // its covariance with the block's mean luma o = Σ_(block) h / 4 times theirs. The nominal filters of the sitings
  // (the 2 × 2 mean; MPEG-2's [1 2 1]/4 ⊗ [½ ½]; one pixel): wider filters of the same siting have less noise,
  // so their σ is conservative.
  const double h2 = f.siting == ChromaSiting::kTopLeft ? 1.0 : f.siting == ChromaSiting::kLeft ? 3.0 / 16 : 0.25;
  const double overlap = f.siting == ChromaSiting::kLeft ? 3.0 / 16 : 0.25;
  double a_p2 = 0, a_yp = 0, a_y2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double a_p = (e[0] * a_cb[k] + e[1] * a_cr[k]) / kappa;
    a_p2 += a_p * a_p, a_yp += a_y[k] * a_p, a_y2 += a_y[k] * a_y[k];
  }
  const double q_gain = (0.25 * a_y2 + h2 * a_p2 - 2.0 * overlap * a_yp) / a_y2;
  const double q_quantisation = kQuantisationVariance / (kappa * kappa);
  // The boundary weights' first moments: the luma part of a block's weight, (L_G − L)/D, is spread over its 4
  // pixels as their luma is (full resolution); the chroma part, (p − p_G)/(κ·D), sits where the chroma sample
  // sits (the siting's offset from the block centre). Both are linear in the pixels, so how the camera filtered
  // its chroma moves no centroid: only where the filter is centred matters.
  // Interior blocks weigh 1, but their chroma part sits at the siting too (the sampled chroma field is consistent
  // only as a whole: a sited lattice represents the marker's chroma region shifted by the offset at its edges, which
  // the interior's samples balance), so they carry its shift, with the mean background of the ring.
  double site_dx = 0, site_dy = 0;
  ChromaSiteOffset(f.siting, &site_dx, &site_dy);
  double ring_p = 0, ring_l = 0;
  for (std::size_t b = 0; b < nw; ++b) {
    if (kind[b] == 5) ring_p += proj(b), ring_l += chan(2, b);
  }
  ring_p /= num_ring, ring_l /= num_ring;
  // Var(q) of a block of background and of marker (their shot noise differs), the equal-variance model of q_gain.
  // (Splitting the luma variances into read and shot noise per R'G'B' channel changed z/2n on the default scenario
  // by 0.01 only: measured, left out.)
  const double var_bg = q_gain * ring_luma_var, var_mk = q_gain * marker_luma_var;
  double ring_d = ring_l - ring_p / kappa;
  if (std::abs(ring_d) < 1.0) ring_d = ring_d < 0 ? -1.0 : 1.0;

  // Weights: interior 1; inner and outer boundary blocks their coverage c.
  double sw = 0, sx = 0, sy = 0, ssw = 0, ssx = 0, ssy = 0, sxx = 0, sxy = 0, syy = 0;
  // The local background's own noise: a boundary weight w = 1 − q/D moves by (1 − w)/(D·n_G) with each of the
  // n_G ring blocks its D averages, coherently for every boundary block that shares them. Per ring block
  // Σ ∂w/∂q_r·{x, y, 1}, for Var(x̄) += Σ_r Var(q_r)·(Σ ∂w/∂q_r·(x − x̄))² / W² (measured without it: z/2n 1.69 on
  // the default scenario with the true noise).
  ref_.assign(nw * 3, 0.0);
  double svar = 0, svar_x = 0, svar_y = 0, svar_xx = 0, svar_yy = 0;  // Σ σ_w²·{1, x, y, x², y²}
  for (int j = 0; j < wh; ++j) {
    for (int i = 0; i < ww; ++i) {
      const std::size_t b = at(i, j);
      const float k = kind[b];
      double weight = 0.0, weight_var = 0.0, shift_x = 0.0, shift_y = 0.0;  // Σ weight·(x − x_b) of the block
      double shape_weight = 0.0;  // the weight as a coverage, for the region's shape (second moments)
      if (k == 2) {
        weight = shape_weight = 1.0;
        const double chroma_part = (proj(b) - ring_p) / (kappa * ring_d);
        shift_x = chroma_part * site_dx, shift_y = chroma_part * site_dy;
      } else if (k == 1 || k == 4) {
        // The background near the block: ring blocks within 3 blocks, else within 6, else all of them.
        double pg = 0, lg = 0;
        int ng = 0;
        near_.clear();
        for (int radius = 3; radius <= 6 && ng == 0; radius += 3) {
          for (int dj = -radius; dj <= radius; ++dj) {
            for (int di = -radius; di <= radius; ++di) {
              const int ii = i + di, jj = j + dj;
              if (ii < 0 || jj < 0 || ii >= ww || jj >= wh || kind[at(ii, jj)] != 5) continue;
              pg += proj(at(ii, jj)), lg += chan(2, at(ii, jj)), ++ng;
              near_.push_back(static_cast<int>(at(ii, jj)));
            }
          }
        }
        if (ng == 0) {
          for (std::size_t r = 0; r < nw; ++r) {
            if (kind[r] == 5) pg += proj(r), lg += chan(2, r), ++ng, near_.push_back(static_cast<int>(r));
          }
        }
        pg /= ng, lg /= ng;
        double denominator = lg - pg / kappa;
        if (std::abs(denominator) < 1.0) denominator = denominator < 0 ? -1.0 : 1.0;  // marker as bright as nothing
        // A block's weight is its luma part (L_G − L)/D ∈ [1 − A, 0] plus its chroma part (p − p_G)/(κ·D) ∈ [0, A],
        // A = (p_M − p_G)/(κ·D) the chroma part of a covered block. Where the chroma sample's footprint is the
        // block's (the 2 × 2 mean) the two parts cover the same pixels and the sum is in [0, 1]; a sited or wider
        // chroma sample sees other pixels than the block's luma, and the sum can reach [1 − A, A] (A ≈ 2 for a
        // marker twice as bright as its surround).
        const double a = std::abs((mk_proj - pg) / (kappa * denominator));
        const double raw = 1.0 - (chan(2, b) - proj(b) / kappa) / denominator;
        weight = std::clamp(raw, std::min(0.0, 1.0 - a) - kWeightMargin, std::max(1.0, a) + kWeightMargin);
        shape_weight = std::clamp(raw, -kWeightMargin, 1.0 + kWeightMargin);
        if (weight == raw) {
          const double chroma_part = (proj(b) - pg) / (kappa * denominator);
          shift_x = chroma_part * site_dx - chan(4, b) / (4.0 * denominator);
          shift_y = chroma_part * site_dy - chan(5, b) / (4.0 * denominator);
        }
        if (weight == raw) {
          const double u = (1.0 - weight) / (denominator * ng);
          const double bx_px = 2.0 * (wx0 + i) + 0.5, by_px = 2.0 * (wy0 + j) + 0.5;
          for (const int r : near_) ref_[3 * r] += u * bx_px, ref_[3 * r + 1] += u * by_px, ref_[3 * r + 2] += u;
        }
        const double cover = std::clamp(weight, 0.0, 1.0);
        weight_var = ((1.0 - cover) * var_bg + cover * var_mk + q_quantisation) / (denominator * denominator);
      }
      if (weight == 0.0 && weight_var == 0.0) continue;
      const double px = 2.0 * (wx0 + i) + 0.5, py = 2.0 * (wy0 + j) + 0.5;
      sw += weight, sx += weight * px + shift_x, sy += weight * py + shift_y;
      ssw += shape_weight, ssx += shape_weight * px, ssy += shape_weight * py;
      sxx += shape_weight * px * px, sxy += shape_weight * px * py, syy += shape_weight * py * py;
      svar += weight_var, svar_x += weight_var * px, svar_y += weight_var * py;
      svar_xx += weight_var * px * px, svar_yy += weight_var * py * py;
    }
  }
  if (!(sw > 0.0) || !(ssw > 0.0)) {
    ++stats_.rejects.too_small;
    return false;
  }
  MarkerDetection d;
  d.color_class = c.cls - 1;
  d.x = sx / sw;
  d.y = sy / sw;
  d.area_px = 4.0 * sw;
  // Covariance of the region: the blocks' weighted scatter plus each block's own 2 × 2 px extent (2²/12).
  // The shape is the coverage weights' (each clamped to [−½, 1½]): where the chroma is sited off the block centre
  // a block's luma and chroma parts see different pixels, so its centroid weight is no coverage; their sum is.
  const double mx = ssx / ssw, my = ssy / ssw;
  const double cxx = sxx / ssw - mx * mx + 1.0 / 3.0, cyy = syy / ssw - my * my + 1.0 / 3.0;
  const double cxy = sxy / ssw - mx * my;
  const double half_tr = 0.5 * (cxx + cyy), disc = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
  const double l1 = half_tr + disc, l2 = std::max(half_tr - disc, 0.0);
  d.major_axis_px = 4.0 * std::sqrt(l1);
  d.minor_axis_px = 4.0 * std::sqrt(l2);
  d.axis_ratio = l1 > 0 ? std::sqrt(l2 / l1) : 0.0;
  const double ellipse_area = 4.0 * std::numbers::pi * std::sqrt(l1 * l2);
  const double shape_area = 4.0 * ssw;
  d.fill_ratio = ellipse_area > 0 ? std::min(shape_area, ellipse_area) / std::max(shape_area, ellipse_area) : 0.0;
  double su = 0, sv = 0, snorm = 0;
  for (std::size_t b = 0; b < nw; ++b) {
    if (kind[b] != 1 && kind[b] != 2) continue;
    su += chan(0, b), sv += chan(1, b), snorm += std::hypot(chan(0, b), chan(1, b));
  }
  d.colour_consistency = snorm > 0 ? std::hypot(su, sv) / snorm : 0.0;
  // Each factor is in [0, 1]; the clamp only removes rounding (the wire requires quality in [0, 1]).
  d.quality = std::clamp(d.axis_ratio * d.fill_ratio * d.colour_consistency, 0.0, 1.0);
  // σ of the centroid: Var(x̄) = Σ σ_w²·(x − x̄)² / W² per axis, from the boundary weights' noise; plus the floor.
  double ref_x = 0, ref_y = 0;
  for (std::size_t r = 0; r < nw; ++r) {
    if (kind[r] != 5) continue;
    const double cx = ref_[3 * r] - d.x * ref_[3 * r + 2], cy = ref_[3 * r + 1] - d.y * ref_[3 * r + 2];
    ref_x += cx * cx, ref_y += cy * cy;
  }
  const double ref_var = var_bg + q_quantisation;
  const double vx = (svar_xx - 2.0 * d.x * svar_x + d.x * d.x * svar + ref_var * ref_x) / (sw * sw);
  const double vy = (svar_yy - 2.0 * d.y * svar_y + d.y * d.y * svar + ref_var * ref_y) / (sw * sw);
  const double floor = ModelSigmaPx(f.siting, 2.0 * std::sqrt(d.area_px / std::numbers::pi));
  d.sigma_px = std::sqrt(0.5 * (std::max(vx, 0.0) + std::max(vy, 0.0)) + floor * floor);
  if (d.area_px < options_.min_area_px) {
    ++stats_.rejects.too_small;
    return false;
  }
  if (d.area_px > options_.max_area_px) {
    ++stats_.rejects.too_large;
    return false;
  }
  if (d.quality < options_.min_quality) {
    ++stats_.rejects.low_quality;
    return false;
  }
  *out = d;
  return true;
}

}  // namespace lightcap::edge
