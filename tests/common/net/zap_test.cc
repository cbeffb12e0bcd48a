// The ZAP handler in a real CURVE handshake over tcp://127.0.0.1: an allow-listed client gets through (user id =
// its key), another is refused, counted and told so (ZAP status 400); malformed requests are answered and counted.
#include "common/net/zap.h"

#include <gtest/gtest.h>
#include <zmq.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "common/base/error.h"
#include "common/net/curve.h"
#include "tests/testing/test_support.h"

namespace lightcap::net {
namespace {

using namespace std::chrono_literals;
// Generous: the aarch64 build runs this under qemu; a pass takes milliseconds natively.
constexpr auto kTimeout = 10s;

void SetInt(void* socket, int option, int value) { ASSERT_EQ(zmq_setsockopt(socket, option, &value, sizeof value), 0); }

void SetKey(void* socket, int option, const std::string& z85) {
  ASSERT_EQ(zmq_setsockopt(socket, option, z85.c_str(), z85.size() + 1), 0);  // 41 bytes: Z85 text
}

// One frame, waiting at most kTimeout; nullopt on timeout. `user_id` gets the message's "User-Id" property.
std::optional<std::string> Receive(void* socket, std::string* user_id = nullptr,
                                   std::chrono::milliseconds timeout = kTimeout) {
  zmq_pollitem_t item{socket, 0, ZMQ_POLLIN, 0};
  if (zmq_poll(&item, 1, static_cast<long>(timeout.count())) <= 0) return std::nullopt;
  zmq_msg_t msg;
  zmq_msg_init(&msg);
  if (zmq_msg_recv(&msg, socket, ZMQ_DONTWAIT) < 0) {
    zmq_msg_close(&msg);
    return std::nullopt;
  }
  std::string text(static_cast<const char*>(zmq_msg_data(&msg)), zmq_msg_size(&msg));
  if (user_id != nullptr) {
    const char* user = zmq_msg_gets(&msg, "User-Id");
    *user_id = user != nullptr ? user : "";
  }
  zmq_msg_close(&msg);
  return text;
}

// A CURVE server (ROUTER) with a ZapAuthenticator, and CURVE clients (DEALERs) in a context of their own.
class ZapHandshakeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_keys_ = GenerateCurveKeypair();
    allowed_keys_ = GenerateCurveKeypair();
    stranger_keys_ = GenerateCurveKeypair();
    server_context_ = zmq_ctx_new();
    client_context_ = zmq_ctx_new();
    zap_ = std::make_unique<ZapAuthenticator>(server_context_, std::set<std::string>{allowed_keys_.public_z85},
                                              [this](const ZapRefusal& r) {
                                                std::lock_guard<std::mutex> lock(mutex_);
                                                refusals_.push_back(r);
                                              });
    router_ = zmq_socket(server_context_, ZMQ_ROUTER);
    SetInt(router_, ZMQ_LINGER, 0);
    SetInt(router_, ZMQ_CURVE_SERVER, 1);
    SetKey(router_, ZMQ_CURVE_SECRETKEY, server_keys_.secret_z85);
    ASSERT_EQ(zmq_bind(router_, "tcp://127.0.0.1:*"), 0) << zmq_strerror(zmq_errno());
    char endpoint[256];
    size_t size = sizeof endpoint;
    ASSERT_EQ(zmq_getsockopt(router_, ZMQ_LAST_ENDPOINT, endpoint, &size), 0);
    endpoint_ = endpoint;
  }

  void TearDown() override {
    for (void* s : clients_) zmq_close(s);
    zmq_ctx_term(client_context_);
    zmq_close(router_);
    zap_.reset();  // before the term, which waits for every socket of the context
    zmq_ctx_term(server_context_);
  }

  void* Client(const CurveKeypair& keys, const std::string& routing_id) {
    void* s = zmq_socket(client_context_, ZMQ_DEALER);
    clients_.push_back(s);
    SetInt(s, ZMQ_LINGER, 0);
    zmq_setsockopt(s, ZMQ_ROUTING_ID, routing_id.data(), routing_id.size());
    SetKey(s, ZMQ_CURVE_SERVERKEY, server_keys_.public_z85);
    SetKey(s, ZMQ_CURVE_PUBLICKEY, keys.public_z85);
    SetKey(s, ZMQ_CURVE_SECRETKEY, keys.secret_z85);
    return s;
  }

  std::vector<ZapRefusal> Refusals() {
    std::lock_guard<std::mutex> lock(mutex_);
    return refusals_;
  }

  CurveKeypair server_keys_, allowed_keys_, stranger_keys_;
  void* server_context_ = nullptr;
  void* client_context_ = nullptr;
  std::unique_ptr<ZapAuthenticator> zap_;
  void* router_ = nullptr;
  std::string endpoint_;
  std::vector<void*> clients_;
  std::mutex mutex_;
  std::vector<ZapRefusal> refusals_;
};

TEST_F(ZapHandshakeTest, AllowListedKeyGetsThroughWithItsKeyAsUserId) {
  void* client = Client(allowed_keys_, "good");
  ASSERT_EQ(zmq_connect(client, endpoint_.c_str()), 0);
  ASSERT_EQ(zmq_send(client, "hello", 5, 0), 5);
  std::string user_id;
  ASSERT_EQ(Receive(router_), std::optional<std::string>("good"));  // routing id frame
  ASSERT_EQ(Receive(router_, &user_id), std::optional<std::string>("hello"));
  EXPECT_EQ(user_id, allowed_keys_.public_z85);
  // And back: the connection is a working encrypted one both ways.
  zmq_send(router_, "good", 4, ZMQ_SNDMORE);
  zmq_send(router_, "welcome", 7, 0);
  EXPECT_EQ(Receive(client), std::optional<std::string>("welcome"));
  EXPECT_EQ(zap_->accepted(), 1u);
  EXPECT_EQ(zap_->refused(), 0u);
  EXPECT_TRUE(Refusals().empty());
}

TEST_F(ZapHandshakeTest, OtherKeyIsRefusedCountedAndToldStatus400) {
  void* client = Client(stranger_keys_, "stranger");
  ASSERT_EQ(zmq_socket_monitor(client, "inproc://zap-test-monitor", ZMQ_EVENT_HANDSHAKE_FAILED_AUTH), 0);
  void* monitor = zmq_socket(client_context_, ZMQ_PAIR);
  clients_.push_back(monitor);
  SetInt(monitor, ZMQ_LINGER, 0);
  ASSERT_EQ(zmq_connect(monitor, "inproc://zap-test-monitor"), 0);
  ASSERT_EQ(zmq_connect(client, endpoint_.c_str()), 0);
  zmq_send(client, "hello", 5, ZMQ_DONTWAIT);

  // The client hears of the refusal: event HANDSHAKE_FAILED_AUTH with the ZAP status code as its value.
  const std::optional<std::string> event = Receive(monitor);
  ASSERT_TRUE(event.has_value()) << "no handshake failure within the timeout";
  ASSERT_GE(event->size(), 6u);
  uint16_t id = 0;
  uint32_t value = 0;
  std::memcpy(&id, event->data(), sizeof id);
  std::memcpy(&value, event->data() + 2, sizeof value);
  EXPECT_EQ(id, ZMQ_EVENT_HANDSHAKE_FAILED_AUTH);
  EXPECT_EQ(value, 400u);
  Receive(monitor, nullptr, 1s);  // the event's second frame (the endpoint)

  // Counted and reported (the client retries every reconnect interval: every attempt is one refusal).
  EXPECT_GE(zap_->refused(), 1u);
  EXPECT_EQ(zap_->accepted(), 0u);
  const std::vector<ZapRefusal> refusals = Refusals();
  ASSERT_FALSE(refusals.empty());
  EXPECT_EQ(refusals[0].public_z85, stranger_keys_.public_z85);
  EXPECT_EQ(refusals[0].mechanism, "CURVE");
  EXPECT_EQ(refusals[0].address, "127.0.0.1");
  EXPECT_EQ(refusals[0].refused, 1u);
  // Nothing of it reaches the server.
  EXPECT_EQ(Receive(router_, nullptr, 300ms), std::nullopt);

  // An allowed client on the same server still gets through, and is counted apart.
  void* good = Client(allowed_keys_, "good");
  ASSERT_EQ(zmq_connect(good, endpoint_.c_str()), 0);
  ASSERT_EQ(zmq_send(good, "hello", 5, 0), 5);
  EXPECT_EQ(Receive(router_), std::optional<std::string>("good"));
  EXPECT_EQ(Receive(router_), std::optional<std::string>("hello"));
  EXPECT_EQ(zap_->accepted(), 1u);
}

// A request that is not a ZAP 1.0 request (here from a REQ socket of the same context) is answered 400, counted.
TEST_F(ZapHandshakeTest, MalformedRequestIsAnsweredAndRefused) {
  void* req = zmq_socket(server_context_, ZMQ_REQ);
  SetInt(req, ZMQ_LINGER, 0);
  ASSERT_EQ(zmq_connect(req, "inproc://zeromq.zap.01"), 0);
  zmq_send(req, "1.0", 3, ZMQ_SNDMORE);
  zmq_send(req, "42", 2, ZMQ_SNDMORE);
  zmq_send(req, "", 0, 0);  // 3 frames: too few
  std::vector<std::string> reply;
  for (std::optional<std::string> f = Receive(req); f; f = Receive(req, nullptr, 200ms)) reply.push_back(*f);
  zmq_close(req);
  ASSERT_EQ(reply.size(), 6u);
  EXPECT_EQ(reply[0], "1.0");
  EXPECT_EQ(reply[1], "42");
  EXPECT_EQ(reply[2], "400");
  EXPECT_EQ(reply[4], "");  // no user id
  EXPECT_EQ(zap_->refused(), 1u);
  ASSERT_EQ(Refusals().size(), 1u);
  EXPECT_EQ(Refusals()[0].mechanism, "");
}

TEST(ZapAuthenticator, OnePerContextAndStopIsIdempotentAndPrompt) {
  void* context = zmq_ctx_new();
  void* other_context = zmq_ctx_new();
  {
    ZapAuthenticator zap(context, {});
    try {
      ZapAuthenticator second(context, {});
      ADD_FAILURE() << "a second handler bound the same endpoint";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cannot bind the ZAP handler at inproc://zeromq.zap.01"), std::string::npos)
          << e.what();
    }
    // inproc endpoints belong to their context: another context has a handler of its own.
    EXPECT_NO_THROW(ZapAuthenticator other(other_context, {}));
    const auto t0 = std::chrono::steady_clock::now();
    zap.Stop();
    // The poll period is 50 ms; 1 s leaves room for a loaded machine or qemu.
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
    zap.Stop();
  }
  zmq_ctx_term(other_context);
  zmq_ctx_term(context);
}

}  // namespace
}  // namespace lightcap::net
