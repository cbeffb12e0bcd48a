// The calibration pattern on the wire: lightcap's PatternKind and PatternDetection as lightcap.v1 messages.
//
// One place for the mapping, shared by the edge's detector, `lightcap import`, calibration's session reader and
// the simulator (docs/wire.md, PatternDetection).
#pragma once

#include "common/pattern/pattern_detector.h"
#include "common/studio/studio.h"
#include "proto/lightcap/v1/wire.pb.h"

namespace lightcap::wire {

// PatternKind → the wire's kind.
[[nodiscard]] v1::PatternKind WirePatternKind(PatternKind kind);

// Fills *out with a found detection of `pattern`: kind, rows, cols, the points' pixels (x, y interleaved) and,
// when not every point of the pattern was found, each point's index (docs/wire.md). Leaves sigma_px unset.
void ToWirePattern(const CalibrationPattern& pattern, const PatternDetection& detection, v1::PatternDetection* out);

}  // namespace lightcap::wire
