// Control client of lightcap serve (docs/serve.md "Control").
#include "host/serve/control_client.h"

#include <zmq.h>

#include <fstream>
#include <sstream>

#include "common/base/error.h"

namespace lightcap::serve {

std::string ControlEndpointOf(const std::filesystem::path& session_dir) {
  const std::filesystem::path file = session_dir / "serve.json";
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": no running lightcap serve for this session (start lightcap serve first)");
  try {
    std::stringstream text;
    text << in.rdbuf();
    return nlohmann::json::parse(text.str()).at("control_endpoint").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string() + ": control_endpoint: " + e.what());
  }
}

nlohmann::json ControlRequest(const std::string& endpoint, const nlohmann::json& request, int timeout_ms) {
  void* context = zmq_ctx_new();
  void* req = zmq_socket(context, ZMQ_REQ);
  int linger = 0;
  zmq_setsockopt(req, ZMQ_LINGER, &linger, sizeof linger);
  zmq_setsockopt(req, ZMQ_RCVTIMEO, &timeout_ms, sizeof timeout_ms);
  zmq_setsockopt(req, ZMQ_SNDTIMEO, &timeout_ms, sizeof timeout_ms);
  const auto fail = [&](const std::string& why) {
    zmq_close(req);
    zmq_ctx_term(context);
    throw InputError("control " + endpoint + ": " + why);
  };
  if (zmq_connect(req, endpoint.c_str()) != 0) fail(zmq_strerror(zmq_errno()));
  const std::string text = request.dump();
  if (zmq_send(req, text.data(), text.size(), 0) < 0) fail("cannot send the request (is lightcap serve running?)");
  zmq_msg_t msg;
  zmq_msg_init(&msg);
  if (zmq_msg_recv(&msg, req, 0) < 0) {
    zmq_msg_close(&msg);
    fail("no reply within " + std::to_string(timeout_ms) + " ms (is lightcap serve running?)");
  }
  const std::string reply(static_cast<const char*>(zmq_msg_data(&msg)), zmq_msg_size(&msg));
  zmq_msg_close(&msg);
  zmq_close(req);
  zmq_ctx_term(context);
  try {
    return nlohmann::json::parse(reply);
  } catch (const nlohmann::json::exception& e) {
    throw InputError("control " + endpoint + ": the reply is not JSON: " + e.what());
  }
}

}  // namespace lightcap::serve
