// InputError formatting.
#include "common/base/error.h"

namespace lightcap {

std::string FormatInputMessage(const InputLocation& where, const std::string& problem) {
  std::string out;
  if (!where.file.empty()) {
    out += where.file;
    if (where.line > 0) out += ":" + std::to_string(where.line);
    out += ": ";
  }
  if (!where.field.empty()) out += where.field + ": ";
  out += problem;
  // One line, always: a problem text never spans lines in a terminal or a log.
  for (char& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return out;
}

InputError::InputError(InputLocation where, const std::string& problem)
    : std::runtime_error(FormatInputMessage(where, problem)), where_(std::move(where)) {}

}  // namespace lightcap
