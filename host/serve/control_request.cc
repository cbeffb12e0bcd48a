// Type and range checks of lightcap serve's control requests (host/serve/control_request.h).
#include "host/serve/control_request.h"

#include <cstdint>
#include <limits>

namespace lightcap::serve {
namespace {

using json = nlohmann::json;

// "" when `key` is absent, or present and of the kind `ok` accepts; else "op: key: expected <what>".
template <typename Ok>
std::string Field(const json& q, const std::string& op, const char* key, const char* what, Ok ok) {
  if (!q.contains(key) || ok(q[key])) return "";
  return op + ": " + key + ": expected " + what;
}

bool IsString(const json& v) { return v.is_string(); }
bool IsUint32(const json& v) {
  return v.is_number_unsigned() && v.get<uint64_t>() <= std::numeric_limits<uint32_t>::max();
}
bool IsInt64(const json& v) {
  return v.is_number_integer() &&
         (!v.is_number_unsigned() || v.get<uint64_t>() <= uint64_t{std::numeric_limits<int64_t>::max()});
}
bool IsStrings(const json& v) {
  if (!v.is_array()) return false;
  for (const json& e : v)
    if (!e.is_string()) return false;
  return true;
}
bool IsNumbers(const json& v) {
  if (!v.is_array()) return false;
  for (const json& e : v)
    if (!e.is_number()) return false;
  return true;
}

}  // namespace

std::string ControlRequestProblem(const json& q) {
  if (!q.is_object()) return "control request: expected a JSON object such as {\"op\": \"status\"}";
  if (std::string p = Field(q, "control request", "op", "a string", IsString); !p.empty()) return p;
  const std::string op = q.value("op", "");
  std::string p;
  const auto check = [&](const char* key, const char* what, bool (*ok)(const json&)) {
    if (p.empty()) p = Field(q, op, key, what, ok);
  };
  if (op == "phase") {
    check("phase", "a string", IsString);
    check("action", "a string", IsString);
  } else if (op == "capture") {
    check("probe_index", "an integer in [0, 4294967295]", IsUint32);
    check("capture_timestamp_ns", "an integer (ns, in the range of int64)", IsInt64);
    check("purpose", "a string", IsString);
    check("image_files", "an array of strings", IsStrings);
    check("exposure_times_s", "an array of numbers", IsNumbers);
  } else if (op == "mode") {
    check("mode", "a string", IsString);
    check("unit", "a string", IsString);
    check("pattern_every_nth_frame", "an integer in [0, 4294967295]", IsUint32);
  }
  return p;
}

}  // namespace lightcap::serve
