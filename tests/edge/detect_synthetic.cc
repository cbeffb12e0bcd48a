// Synthetic marker and circle-grid frames for the edge detector tests and benchmark.
#include "tests/edge/detect_synthetic.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace lightcap::edge::testing {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kSamples = 16;  // per pixel axis, for edge pixels

MarkerColorClass Class(const char* name, double h0, double h1) {
  MarkerColorClass c;
  c.name = name;
  c.hue_min_rad = h0 * kDeg;
  c.hue_max_rad = h1 * kDeg;
  c.min_saturation = 0.5;
  c.min_value = 0.25;
  return c;
}

// Smooth grey background: gradient plus two low-frequency sinusoids, level ≈ 110 DN.
std::vector<uint8_t> Background(int width, int height, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
  const double p1 = phase(rng), p2 = phase(rng);
  std::vector<uint8_t> bgr(static_cast<std::size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double g = 95.0 + 30.0 * y / height + 12.0 * std::sin(x / 37.0 + p1) * std::cos(y / 53.0 + p2);
      const uint8_t v = static_cast<uint8_t>(std::clamp(std::lround(g), 0L, 255L));
      uint8_t* p = &bgr[3 * (static_cast<std::size_t>(y) * width + x)];
      p[0] = p[1] = p[2] = v;
    }
  }
  return bgr;
}

// Coverage of pixel (x, y) by an ellipse (centre, semi-axes a ≥ b, major axis at angle), in [0, 1].
double Coverage(const SyntheticDisc& d, int x, int y) {
  const double c = std::cos(d.angle_rad), s = std::sin(d.angle_rad);
  const double a = d.radius_px, b = d.radius_px * d.axis_ratio;
  const auto inside = [&](double px, double py) {
    const double dx = px - d.x, dy = py - d.y;
    const double u = (c * dx + s * dy) / a, v = (-s * dx + c * dy) / b;
    return u * u + v * v <= 1.0;
  };
  // Whole pixel inside or outside: test the distance to the outline against the pixel's half diagonal.
  const double dx = x - d.x, dy = y - d.y;
  const double r = std::hypot(dx, dy);
  if (r + 0.75 < b) return 1.0;
  if (r - 0.75 > a) return 0.0;
  int n = 0;
  for (int j = 0; j < kSamples; ++j) {
    for (int i = 0; i < kSamples; ++i) {
      n += inside(x - 0.5 + (i + 0.5) / kSamples, y - 0.5 + (j + 0.5) / kSamples);
    }
  }
  return static_cast<double>(n) / (kSamples * kSamples);
}

void Paint(std::vector<uint8_t>* bgr, int width, int height, const SyntheticDisc& d) {
  const int x0 = std::max(0, static_cast<int>(std::floor(d.x - d.radius_px - 1)));
  const int x1 = std::min(width - 1, static_cast<int>(std::ceil(d.x + d.radius_px + 1)));
  const int y0 = std::max(0, static_cast<int>(std::floor(d.y - d.radius_px - 1)));
  const int y1 = std::min(height - 1, static_cast<int>(std::ceil(d.y + d.radius_px + 1)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double c = Coverage(d, x, y);
      if (c == 0.0) continue;
      uint8_t* p = &(*bgr)[3 * (static_cast<std::size_t>(y) * width + x)];
      for (int k = 0; k < 3; ++k) {
        const double target = d.rgb[2 - k];  // BGR order
        p[k] = static_cast<uint8_t>(std::clamp(std::lround(c * target + (1.0 - c) * p[k]), 0L, 255L));
      }
    }
  }
}

}  // namespace

std::vector<MarkerColorClass> DefaultColorClasses() {
  return {Class("red", 340, 20), Class("yellow", 40, 70), Class("green", 100, 150), Class("blue", 200, 250)};
}

void ClassColour(int k, double rgb[3]) {
  static constexpr double kHueDeg[] = {0.0, 55.0, 125.0, 225.0};
  const double h = kHueDeg[k % 4] / 60.0, v = 0.85 * 255.0, chroma = 0.85 * v;
  const double x = chroma * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0)), m = v - chroma;
  double r = 0, g = 0, b = 0;
  if (h < 1) r = chroma, g = x;
  else if (h < 2) r = x, g = chroma;
  else if (h < 3) g = chroma, b = x;
  else if (h < 4) g = x, b = chroma;
  else if (h < 5) r = x, b = chroma;
  else r = chroma, b = x;
  rgb[0] = r + m, rgb[1] = g + m, rgb[2] = b + m;
}

std::vector<uint8_t> DrawDiscs(int width, int height, const std::vector<SyntheticDisc>& discs, uint64_t seed) {
  std::vector<uint8_t> bgr = Background(width, height, seed);
  for (const SyntheticDisc& d : discs) Paint(&bgr, width, height, d);
  return bgr;
}

std::vector<uint8_t> DrawCircleGrid(int width, int height, int rows, int cols, double spacing_px,
                                    double diameter_px, double x0, double y0, uint64_t seed) {
  std::vector<SyntheticDisc> board(1);
  board[0].x = x0 + spacing_px * (cols - 0.5);
  board[0].y = y0 + spacing_px * (rows - 1) / 2.0;
  std::vector<uint8_t> bgr = Background(width, height, seed);
  // The white board: a rectangle with a margin of one spacing around the circles.
  const int bx0 = std::max(0, static_cast<int>(x0 - spacing_px)), by0 = std::max(0, static_cast<int>(y0 - spacing_px));
  const int bx1 = std::min(width - 1, static_cast<int>(x0 + spacing_px * (2 * cols - 1) + spacing_px));
  const int by1 = std::min(height - 1, static_cast<int>(y0 + spacing_px * (rows - 1) + spacing_px));
  for (int y = by0; y <= by1; ++y) {
    for (int x = bx0; x <= bx1; ++x) std::fill_n(&bgr[3 * (static_cast<std::size_t>(y) * width + x)], 3, 220);
  }
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      SyntheticDisc d;
      d.x = x0 + (2 * j + i % 2) * spacing_px;
      d.y = y0 + i * spacing_px;
      d.radius_px = diameter_px / 2;
      d.rgb[0] = d.rgb[1] = d.rgb[2] = 20;
      Paint(&bgr, width, height, d);
    }
  }
  return bgr;
}

}  // namespace lightcap::edge::testing
