// The --pattern option (pattern_option.h).
#include "host/cli/pattern_option.h"

#include <charconv>
#include <cstdlib>

#include "common/base/error.h"

namespace lightcap::cli {

// "acircles:11x4:0.02" / "chessboard:6x9:0.025": kind, rows x cols (circle rows x circles per row, or inner corner
// rows x columns), spacing in metres.
CalibrationPattern ParsePattern(const std::string& text) {
  const std::string usage =
      "--pattern: expected acircles:ROWSxCOLS:SPACING_M or chessboard:ROWSxCOLS:SQUARE_M, got '" + text + "'";
  const std::size_t a = text.find(':'), b = text.find(':', a == std::string::npos ? 0 : a + 1);
  if (a == std::string::npos || b == std::string::npos) throw InputError(usage);
  const std::string kind = text.substr(0, a), size = text.substr(a + 1, b - a - 1), spacing = text.substr(b + 1);
  CalibrationPattern p;
  if (kind == "acircles") {
    p.kind = PatternKind::kAsymmetricCircles;
  } else if (kind == "chessboard") {
    p.kind = PatternKind::kChessboard;
  } else {
    throw InputError(usage);
  }
  const std::size_t x = size.find('x');
  if (x == std::string::npos) throw InputError(usage);
  const auto parse_int = [&](const std::string& s, int* v) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
    if (ec != std::errc() || end != s.data() + s.size()) throw InputError(usage);
  };
  parse_int(size.substr(0, x), &p.rows);
  parse_int(size.substr(x + 1), &p.cols);
  char* end = nullptr;
  p.spacing_m = std::strtod(spacing.c_str(), &end);
  if (end == spacing.c_str() || *end != '\0' || !(p.spacing_m > 0)) throw InputError(usage);
  if (p.rows < 2 || p.cols < 2) throw InputError("--pattern: at least 2 rows and 2 columns, got '" + text + "'");
  if (p.kind == PatternKind::kAsymmetricCircles) p.circle_diameter_m = 0.5 * p.spacing_m;  // not used to detect
  return p;
}

}  // namespace lightcap::cli
