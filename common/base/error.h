// Error types shared by every layer: InputError names the file, line, field and unit of bad input.
#pragma once

#include <stdexcept>
#include <string>

namespace lightcap {

// Where in an input a problem is: any part may be empty/zero when it does not apply.
struct InputLocation {
  std::string file;   // path as the user gave it, e.g. "studio.yaml"
  int line = 0;       // 1-based; 0 = unknown
  std::string field;  // dotted path inside the file, e.g. "cameras[2].model"
};

// Bad input (a file, a field, a unit, a message): the user can fix it. what() is one line:
//   "studio.yaml:14: cameras[2].model: unknown camera model 'fishy' (expected pinhole_brown_conrady or ...)"
// Host mains catch it, print what() and exit non-zero; the edge catches it before its capture loop.
class InputError : public std::runtime_error {
 public:
  InputError(InputLocation where, const std::string& problem);
  explicit InputError(const std::string& message) : std::runtime_error(message) {}

  const InputLocation& where() const { return where_; }

 private:
  InputLocation where_;
};

// Formats "file:line: field: problem" leaving out the parts that are empty.
std::string FormatInputMessage(const InputLocation& where, const std::string& problem);

}  // namespace lightcap
