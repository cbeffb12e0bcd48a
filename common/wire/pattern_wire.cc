// The calibration pattern on the wire (see pattern_wire.h).
#include "common/wire/pattern_wire.h"

#include <cstddef>
#include <cstdint>

namespace lightcap::wire {

v1::PatternKind WirePatternKind(PatternKind kind) {
  return kind == PatternKind::kAsymmetricCircles ? v1::PATTERN_KIND_ASYMMETRIC_CIRCLES : v1::PATTERN_KIND_CHESSBOARD;
}

void ToWirePattern(const CalibrationPattern& pattern, const PatternDetection& detection, v1::PatternDetection* out) {
  out->set_kind(WirePatternKind(pattern.kind));
  out->set_rows(static_cast<uint32_t>(pattern.rows));
  out->set_cols(static_cast<uint32_t>(pattern.cols));
  for (const Eigen::Vector2d& xy : detection.image_points) {
    out->add_xy(xy.x());
    out->add_xy(xy.y());
  }
  if (detection.image_points.size() != static_cast<std::size_t>(pattern.rows * pattern.cols)) {
    for (int id : detection.point_ids) out->add_point_index(static_cast<uint32_t>(id));
  }
}

}  // namespace lightcap::wire
