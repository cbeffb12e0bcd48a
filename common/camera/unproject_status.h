// Outcome and options of inverting a camera model (pixel → bearing), shared by every camera model.
#pragma once

#include <string>

namespace lightcap {

enum class UnprojectCode {
  kConverged,        // the bearing reprojects onto the pixel within tolerance_px
  kNotConverged,     // the iteration stopped above tolerance_px: the bearing is the best iterate, see residual_px
  kOutsideDomain,    // the pixel is not the image of any ray in the model's domain; the bearing is NaN
  kInvalidArgument,  // wrong parameter count (runtime Unproject) or options that fail Check; the bearing is NaN
};

// "converged", "not_converged", "outside_domain", "invalid_argument".
const char* UnprojectCodeName(UnprojectCode code);

// Options of every model's Unproject.
struct UnprojectOptions {
  int max_iterations = 100;
  // Converged when the bearing reprojects within this distance of the pixel (pixels). The default is ~100× the
  // rounding of a projection at 6000 px, so it is reachable everywhere in the domain.
  double tolerance_px = 1e-10;
  // True when usable; otherwise false and *why (if not null) says which field is wrong.
  bool Check(std::string* why) const;
};

// What Unproject did. Check code (or ok()) before using the bearing.
struct [[nodiscard]] UnprojectStatus {
  UnprojectCode code = UnprojectCode::kNotConverged;
  int iterations = 0;      // solver iterations taken (0 when no iteration was needed or possible)
  double residual_px = 0;  // |Project(bearing) − uv| at the end, pixels; NaN when there is no bearing

  bool ok() const { return code == UnprojectCode::kConverged; }
  // "converged after 4 iterations, residual 1.2e-13 px".
  std::string ToString() const;
};

// Sets the 3 values of bearing to NaN: what a camera model's Unproject leaves when it has no bearing.
void SetNaNBearing(double* bearing);

// The status of an Unproject that has no bearing (kOutsideDomain, kInvalidArgument): sets the bearing to NaN and
// returns `code` with 0 iterations and a NaN residual.
UnprojectStatus NoBearing(UnprojectCode code, double* bearing);

}  // namespace lightcap
