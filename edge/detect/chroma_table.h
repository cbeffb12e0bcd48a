// The marker detector's chroma look-up table: (Cb, Cr) → colour class and the luma interval that class needs.
//
// A colour class (common/studio/studio.h) is a box in HSV of the gamma-encoded R'G'B'. In Y'CbCr the differences
// R' − Y', G' − Y', B' − Y' depend on the chroma alone, so hue and HSV chroma C = max − min are functions of
// (Cb, Cr), and with m = max(R' − Y', G' − Y', B' − Y'):
//   V = Y' + m ≥ min_value          ⇔  Y' ≥ min_value − m
//   S = C / V ≥ min_saturation      ⇔  Y' ≤ C / min_saturation − m
// So one 64 Ki-entry table, built once per (classes, matrix), gives for every chroma pair the only class its hue
// can be in and the interval of Y' in which the pixel is in it: an exact HSV classification without an HSV
// conversion. The bounds are stored for the sum of the 4 luma samples of a 2 × 2 block (0…1020), which is what
// the detector compares (4:2:0: one chroma pair per block). R'G'B' are not clamped to [0, 1] (a frame's YUV is
// used as delivered).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/studio/studio.h"
#include "edge/detect/frame_view.h"

namespace lightcap::edge {

class ChromaClassTable {
 public:
  static constexpr int kMaxClasses = 254;

  // nullopt with *why when `classes` is empty, has more than kMaxClasses, or a class has a saturation or value
  // minimum outside [0, 1] ("color_classes[2].min_saturation: 1.5 is outside [0, 1]").
  [[nodiscard]] static std::optional<ChromaClassTable> Build(const std::vector<MarkerColorClass>& classes,
                                                             YuvMatrix matrix, std::string* why);

  // 1 + the index of the class of a 2 × 2 block with chroma (cb, cr) and luma sum y_sum4 (of its 4 samples),
  // 0 when it is in none.
  int Classify(uint8_t cb, uint8_t cr, int y_sum4) const {
    const uint32_t e = table_[cb | (static_cast<uint32_t>(cr) << 8)];
    const int y_lo = static_cast<int>((e >> 8) & 0x7ff), y_hi = static_cast<int>(e >> 19);
    return (e & 0xff) != 0 && y_sum4 >= y_lo && y_sum4 <= y_hi ? static_cast<int>(e & 0xff) : 0;
  }
  // The raw entry: class + 1 in bits 0–7, lowest y_sum4 in bits 8–18, highest in bits 19–29.
  uint32_t Entry(uint16_t cb_cr) const { return table_[cb_cr]; }

  // Every chroma pair with |Cb − 128| < grey_radius and |Cr − 128| < grey_radius is in no class (≥ 1): the
  // detector skips runs of such near-grey blocks without a look-up.
  int grey_radius() const { return grey_radius_; }
  YuvMatrix matrix() const { return matrix_; }
  int num_classes() const { return num_classes_; }

 private:
  std::vector<uint32_t> table_;
  int grey_radius_ = 1;
  int num_classes_ = 0;
  YuvMatrix matrix_ = YuvMatrix::kBt601Limited;
};

}  // namespace lightcap::edge
