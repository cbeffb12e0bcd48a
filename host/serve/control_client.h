// The client side of `lightcap serve`'s control endpoint (docs/serve.md "Control"): one JSON request, one JSON
// reply, over ZeroMQ REQ/REP on the loopback endpoint that SESSION/serve.json names.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace lightcap::serve {

// The control endpoint of the server running on `session_dir` (its serve.json); InputError when there is none.
std::string ControlEndpointOf(const std::filesystem::path& session_dir);

// Sends `request`, waits up to timeout_ms for the reply; InputError on a timeout or a reply that is not JSON.
nlohmann::json ControlRequest(const std::string& endpoint, const nlohmann::json& request, int timeout_ms = 10000);

}  // namespace lightcap::serve
