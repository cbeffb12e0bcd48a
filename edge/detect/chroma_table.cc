// Builds the chroma → (class, luma interval) table of the marker detector.
#include "edge/detect/chroma_table.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

namespace lightcap::edge {

std::optional<ChromaClassTable> ChromaClassTable::Build(const std::vector<MarkerColorClass>& classes,
                                                        YuvMatrix matrix, std::string* why) {
  const auto fail = [&](std::string text) -> std::optional<ChromaClassTable> {
    if (why != nullptr) *why = std::move(text);
    return std::nullopt;
  };
  if (classes.empty()) return fail("color_classes: no colour class to detect");
  if (classes.size() > kMaxClasses) {
    return fail("color_classes: " + std::to_string(classes.size()) + " classes, at most " +
                std::to_string(kMaxClasses));
  }
  for (std::size_t k = 0; k < classes.size(); ++k) {
    const std::string field = "color_classes[" + std::to_string(k) + "].";
    if (!(classes[k].min_saturation >= 0.0 && classes[k].min_saturation <= 1.0)) {
      return fail(field + "min_saturation: " + std::to_string(classes[k].min_saturation) + " is outside [0, 1]");
    }
    if (!(classes[k].min_value >= 0.0 && classes[k].min_value <= 1.0)) {
      return fail(field + "min_value: " + std::to_string(classes[k].min_value) + " is outside [0, 1]");
    }
  }
  ChromaClassTable t;
  t.matrix_ = matrix;
  t.num_classes_ = static_cast<int>(classes.size());
  t.table_.assign(1 << 16, 0);
  t.grey_radius_ = 128;
  const YuvCoefficients c = CoefficientsOf(matrix);
  const double kg = 1.0 - c.kr - c.kb;
  const double deg = std::numbers::pi / 180.0;
  for (int cr = 0; cr < 256; ++cr) {
    for (int cb = 0; cb < 256; ++cb) {
      const double u = (cb - 128.0) / c.c_scale, v = (cr - 128.0) / c.c_scale;  // Cb', Cr'
      const double dr = 2.0 * (1.0 - c.kr) * v, db = 2.0 * (1.0 - c.kb) * u;
      const double dg = -(2.0 * c.kr * (1.0 - c.kr) * v + 2.0 * c.kb * (1.0 - c.kb) * u) / kg;
      const double mx = std::max({dr, dg, db}), mn = std::min({dr, dg, db});
      const double chroma = mx - mn;
      if (!(chroma > 1e-12)) continue;  // grey: no hue
      double hue_deg;  // HSV hue of R'G'B' (OpenCV's definition, continuous)
      if (mx == dr) {
        hue_deg = 60.0 * (dg - db) / chroma;
      } else if (mx == dg) {
        hue_deg = 120.0 + 60.0 * (db - dr) / chroma;
      } else {
        hue_deg = 240.0 + 60.0 * (dr - dg) / chroma;
      }
      if (hue_deg < 0.0) hue_deg += 360.0;
      for (std::size_t k = 0; k < classes.size(); ++k) {
        const MarkerColorClass& m = classes[k];
        if (!m.HueInRange(hue_deg * deg)) continue;
        // Y' interval, then the 4-sample luma sum: 4·(y_offset + y_scale·Y').
        const double y_lo = m.min_value - mx;
        const double y_hi = m.min_saturation > 0.0 ? chroma / m.min_saturation - mx : 1e9;
        const double s_lo = std::ceil(4.0 * (c.y_offset + c.y_scale * y_lo) - 1e-9);
        const double s_hi = std::floor(4.0 * (c.y_offset + c.y_scale * y_hi) + 1e-9);
        const int lo = static_cast<int>(std::clamp(s_lo, 0.0, 2047.0));
        const int hi = static_cast<int>(std::clamp(s_hi, -1.0, 1020.0));
        if (lo > hi || lo > 1020) break;  // this chroma is never in the class (its hue is in no other)
        t.table_[static_cast<std::size_t>(cb | (cr << 8))] =
            static_cast<uint32_t>(k + 1) | (static_cast<uint32_t>(lo) << 8) | (static_cast<uint32_t>(hi) << 19);
        t.grey_radius_ = std::min(t.grey_radius_, std::max(std::abs(cb - 128), std::abs(cr - 128)));
        break;
      }
    }
  }
  t.grey_radius_ = std::max(t.grey_radius_, 1);
  return t;
}

}  // namespace lightcap::edge
