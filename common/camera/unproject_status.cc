// Names, option checks and text of the Unproject status (see unproject_status.h).
#include "common/camera/unproject_status.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace lightcap {

const char* UnprojectCodeName(UnprojectCode code) {
  switch (code) {
    case UnprojectCode::kConverged:
      return "converged";
    case UnprojectCode::kNotConverged:
      return "not_converged";
    case UnprojectCode::kOutsideDomain:
      return "outside_domain";
    case UnprojectCode::kInvalidArgument:
      return "invalid_argument";
  }
  return "unknown";
}

bool UnprojectOptions::Check(std::string* why) const {
  if (max_iterations < 1) {
    if (why != nullptr) *why = "max_iterations must be >= 1, got " + std::to_string(max_iterations);
    return false;
  }
  if (!(tolerance_px > 0) || !std::isfinite(tolerance_px)) {
    if (why != nullptr) *why = "tolerance_px must be finite and > 0";
    return false;
  }
  return true;
}

std::string UnprojectStatus::ToString() const {
  std::ostringstream os;
  os << UnprojectCodeName(code) << " after " << iterations << " iterations, residual " << residual_px << " px";
  return os.str();
}

void SetNaNBearing(double* bearing) {
  bearing[0] = bearing[1] = bearing[2] = std::numeric_limits<double>::quiet_NaN();
}

UnprojectStatus NoBearing(UnprojectCode code, double* bearing) {
  SetNaNBearing(bearing);
  return UnprojectStatus{code, 0, std::numeric_limits<double>::quiet_NaN()};
}

}  // namespace lightcap
