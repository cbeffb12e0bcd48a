// The ZAP handler thread (see zap.h; ZeroMQ RFC 27/ZAP).
#include "common/net/zap.h"

#include <zmq.h>

#include <cerrno>
#include <vector>

#include "common/base/error.h"
#include "common/net/curve.h"

namespace lightcap::net {
namespace {

constexpr const char* kZapEndpoint = "inproc://zeromq.zap.01";
constexpr int kPollMs = 50;  // how long Stop() waits at most for the thread to notice

// One whole ZAP request (its frames); false when none arrived within the poll period or the context is ending.
bool ReceiveRequest(void* socket, std::vector<std::string>* frames, bool* terminated) {
  frames->clear();
  for (;;) {
    zmq_msg_t msg;
    zmq_msg_init(&msg);
    if (zmq_msg_recv(&msg, socket, 0) < 0) {
      *terminated = zmq_errno() == ETERM;
      zmq_msg_close(&msg);
      return false;  // a multipart message arrives whole, so this is the first frame's timeout
    }
    frames->emplace_back(static_cast<const char*>(zmq_msg_data(&msg)), zmq_msg_size(&msg));
    const bool more = zmq_msg_more(&msg);
    zmq_msg_close(&msg);
    if (!more) return true;
  }
}

}  // namespace

ZapAuthenticator::ZapAuthenticator(void* context, std::set<std::string> allowed_z85, RefusalCallback on_refused)
    : allowed_(std::move(allowed_z85)), on_refused_(std::move(on_refused)) {
  socket_ = zmq_socket(context, ZMQ_REP);
  if (socket_ == nullptr) throw InputError(std::string("ZAP handler: ") + zmq_strerror(zmq_errno()));
  int linger = 0, timeout_ms = kPollMs;
  zmq_setsockopt(socket_, ZMQ_LINGER, &linger, sizeof linger);
  zmq_setsockopt(socket_, ZMQ_RCVTIMEO, &timeout_ms, sizeof timeout_ms);
  if (zmq_bind(socket_, kZapEndpoint) != 0) {
    const std::string why = zmq_strerror(zmq_errno());
    zmq_close(socket_);
    throw InputError(std::string("cannot bind the ZAP handler at ") + kZapEndpoint + ": " + why);
  }
  // The socket moves to the thread here: starting a thread is the full memory barrier ZeroMQ asks for.
  thread_ = std::thread([this] { Loop(); });
}

ZapAuthenticator::~ZapAuthenticator() { Stop(); }

void ZapAuthenticator::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (socket_ != nullptr) zmq_close(socket_);
  socket_ = nullptr;
}

void ZapAuthenticator::Loop() {
  std::vector<std::string> frames;
  bool terminated = false;
  while (!stop_ && !terminated) {
    if (!ReceiveRequest(socket_, &frames, &terminated)) continue;
    // Request: version, request id, domain, address, routing id, mechanism, credentials... (RFC 27).
    const bool well_formed = frames.size() >= 6 && frames[0] == "1.0";
    ZapRefusal r;
    if (well_formed) {
      r.address = frames[3];
      r.mechanism = frames[5];
    }
    if (r.mechanism == "CURVE" && frames.size() >= 7 && frames[6].size() == 32) {
      char text[kZ85KeyChars + 1];
      zmq_z85_encode(text, reinterpret_cast<const uint8_t*>(frames[6].data()), 32);
      r.public_z85 = text;
    }
    const bool ok = !r.public_z85.empty() && allowed_.count(r.public_z85) != 0;
    if (ok) {
      ++accepted_;
    } else {
      r.refused = ++refused_;
      if (on_refused_) on_refused_(r);
    }
    // Reply: version, request id, status code, status text, user id, metadata.
    const std::string reply[] = {"1.0",
                                 frames.size() > 1 ? frames[1] : "",
                                 ok ? "200" : "400",
                                 ok ? "OK" : "key not allowed",
                                 ok ? r.public_z85 : "",
                                 ""};
    for (int i = 0; i < 6; ++i) zmq_send(socket_, reply[i].data(), reply[i].size(), i < 5 ? ZMQ_SNDMORE : 0);
  }
}

}  // namespace lightcap::net
