// The --pattern option of lightcap intrinsics and import: "acircles:11x4:0.02", "chessboard:6x9:0.025".
#pragma once

#include <string>

#include "common/studio/studio.h"

namespace lightcap::cli {

// Kind, rows x cols (circle rows x circles per row, or inner corner rows x columns), spacing in metres; the circle
// diameter (not used to detect) is half the spacing. InputError with the expected form otherwise.
CalibrationPattern ParsePattern(const std::string& text);

}  // namespace lightcap::cli
