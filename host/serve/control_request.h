// The checks a control request of `lightcap serve` passes before the server acts on it (docs/serve.md "Control").
//
// The server reads a request's fields with nlohmann's typed getters; a field of another type or out of the range
// of the type it is read as (a probe_index of 2^40, a capture_timestamp_ns of 1e300) would throw or convert out of
// range. ControlRequestProblem finds those first, so every refusal is the one-line reply {"ok": false, "error": …}.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace lightcap::serve {

// "" when every field the server reads of `request` (by its op) has the type and range it is read as; else one
// line naming the field, e.g. "capture: probe_index: expected an integer in [0, 4294967295]". Fields the op does
// not read are not checked (an older or newer client may send more).
std::string ControlRequestProblem(const nlohmann::json& request);

}  // namespace lightcap::serve
