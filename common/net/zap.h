// The ZAP handler of a CURVE server: accepts only allow-listed client public keys (ZeroMQ RFC 27, docs/wire.md).
//
// A CURVE server socket (ZMQ_CURVE_SERVER) asks the ZAP handler of its ZeroMQ context, at inproc://zeromq.zap.01,
// about every client handshake. ZapAuthenticator is that handler: a thread with a REP socket on that endpoint which
// answers 200 (user id = the client's public key in Z85, what zmq_msg_gets(msg, "User-Id") then returns on every
// message of the connection) for a CURVE client whose key is in the allow-list, and 400 for anything else (another
// key, another mechanism, a malformed request), counting each refusal. Used by lightcap serve and the edge tests'
// receiver.
//
//   void* context = zmq_ctx_new();
//   auto zap = std::make_unique<net::ZapAuthenticator>(context, allowed_z85_keys);  // before the server binds
//   ... zmq_socket(context, ZMQ_ROUTER), ZMQ_CURVE_SERVER, ZMQ_CURVE_SECRETKEY, zmq_bind ...
//   zmq_close(router); zap.reset(); zmq_ctx_term(context);  // the handler's socket is closed before the term
//
// Only one handler can exist per context (the inproc endpoint is bound once). The allow-list is fixed at
// construction, so the thread reads it without a lock.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <thread>

namespace lightcap::net {

// What the handler knows of a refused handshake.
struct ZapRefusal {
  std::string address;     // the client's address as ZeroMQ gives it (e.g. "127.0.0.1"), "" when unknown
  std::string mechanism;   // "CURVE", "NULL", "PLAIN", ... ("" for a malformed request)
  std::string public_z85;  // the client's CURVE public key, "" when not CURVE
  uint64_t refused = 0;    // refusals so far, this one included
};

class ZapAuthenticator {
 public:
  // Called on the handler's thread for every refusal (it must not block: the handshake waits for the reply).
  using RefusalCallback = std::function<void(const ZapRefusal&)>;

  // Binds inproc://zeromq.zap.01 in `context` (a void* from zmq_ctx_new) and starts answering. `allowed_z85`: the
  // client public keys (Z85, 40 characters) to accept. InputError when the endpoint cannot be bound (another handler
  // in the same context).
  ZapAuthenticator(void* context, std::set<std::string> allowed_z85, RefusalCallback on_refused = {});
  // Stop(): the thread ends within one poll period (50 ms) and the socket is closed.
  ~ZapAuthenticator();
  ZapAuthenticator(const ZapAuthenticator&) = delete;
  ZapAuthenticator& operator=(const ZapAuthenticator&) = delete;

  // Ends the thread and closes the socket; handshakes after this wait for a handler that no longer answers.
  // Idempotent; the destructor calls it. Call it before zmq_ctx_term (which waits for every socket to close).
  void Stop();

  uint64_t accepted() const { return accepted_.load(); }
  uint64_t refused() const { return refused_.load(); }

 private:
  void Loop();

  void* socket_ = nullptr;
  const std::set<std::string> allowed_;
  const RefusalCallback on_refused_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> accepted_{0}, refused_{0};
  std::thread thread_;
};

}  // namespace lightcap::net
