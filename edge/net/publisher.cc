// Publisher: DEALER socket, resend buffer, receipts, monitor events (see publisher.h and docs/wire.md "Delivery").
#include "edge/net/publisher.h"

#include <zmq.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/base/log.h"
#include "edge/source/frame_source.h"

namespace lightcap::edge {
namespace {

LogCategory kLog("net");

bool SetOption(void* socket, int option, const void* value, size_t size, const char* name, std::string* why) {
  if (zmq_setsockopt(socket, option, value, size) == 0) return true;
  *why = std::string("zmq_setsockopt(") + name + "): " + zmq_strerror(zmq_errno());
  return false;
}

bool SetInt(void* socket, int option, int value, const char* name, std::string* why) {
  return SetOption(socket, option, &value, sizeof value, name, why);
}

std::string HandshakeEventText(uint16_t event, uint32_t value) {
  switch (event) {
    case ZMQ_EVENT_HANDSHAKE_FAILED_AUTH:
      return "the host refused this unit's key (ZAP status " + std::to_string(value) +
             "; is the unit's public key in the host's allow-list?)";
    case ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL:
      return "protocol error 0x" + [value] {
        char text[16];
        std::snprintf(text, sizeof text, "%x", value);
        return std::string(text);
      }() + " (CURVE keys that do not match the host's?)";
    default:
      return std::string("the connection failed during the handshake (") + std::strerror(static_cast<int>(value)) +
             "; a wrong host public key, or a host that does not speak CURVE?)";
  }
}

}  // namespace

Publisher::Publisher() = default;
Publisher::~Publisher() { Close(); }

bool Publisher::Open(const PublisherOptions& options, std::string* why) {
  options_ = options;
  context_ = zmq_ctx_new();
  socket_ = zmq_socket(context_, ZMQ_DEALER);
  if (socket_ == nullptr) {
    *why = std::string("zmq_socket: ") + zmq_strerror(zmq_errno());
    return false;
  }
  const DeliveryConfig& d = options.delivery;
  if (!SetOption(socket_, ZMQ_ROUTING_ID, options.unit_id.data(), options.unit_id.size(), "ZMQ_ROUTING_ID", why) ||
      !SetInt(socket_, ZMQ_IMMEDIATE, 1, "ZMQ_IMMEDIATE", why) ||
      !SetInt(socket_, ZMQ_RECONNECT_IVL, d.reconnect_interval_ms, "ZMQ_RECONNECT_IVL", why) ||
      !SetInt(socket_, ZMQ_RECONNECT_IVL_MAX, 0, "ZMQ_RECONNECT_IVL_MAX", why) ||
      !SetInt(socket_, ZMQ_SNDHWM, 1000, "ZMQ_SNDHWM", why) || !SetInt(socket_, ZMQ_RCVHWM, 1000, "ZMQ_RCVHWM", why) ||
      !SetInt(socket_, ZMQ_LINGER, 0, "ZMQ_LINGER", why) ||
      // ZMTP heartbeats notice a host that vanished without closing TCP (power cut, cable) within ~2 s.
      !SetInt(socket_, ZMQ_HEARTBEAT_IVL, 500, "ZMQ_HEARTBEAT_IVL", why) ||
      !SetInt(socket_, ZMQ_HEARTBEAT_TIMEOUT, 2000, "ZMQ_HEARTBEAT_TIMEOUT", why)) {
    return false;
  }
  if (options.keys) {
    const CurveKeys& k = *options.keys;
    if (!SetOption(socket_, ZMQ_CURVE_SERVERKEY, k.server_public_key.c_str(), 41, "ZMQ_CURVE_SERVERKEY", why) ||
        !SetOption(socket_, ZMQ_CURVE_PUBLICKEY, k.public_key.c_str(), 41, "ZMQ_CURVE_PUBLICKEY", why) ||
        !SetOption(socket_, ZMQ_CURVE_SECRETKEY, k.secret_key.c_str(), 41, "ZMQ_CURVE_SECRETKEY", why)) {
      *why += " (this libzmq may lack CURVE support)";
      return false;
    }
  }
  const std::string monitor_endpoint = "inproc://lightcap-monitor-" + std::to_string(options.boot_id);
  if (zmq_socket_monitor(socket_, monitor_endpoint.c_str(), ZMQ_EVENT_ALL) != 0) {
    *why = std::string("zmq_socket_monitor: ") + zmq_strerror(zmq_errno());
    return false;
  }
  monitor_ = zmq_socket(context_, ZMQ_PAIR);
  if (monitor_ == nullptr || zmq_connect(monitor_, monitor_endpoint.c_str()) != 0) {
    *why = std::string("monitor socket: ") + zmq_strerror(zmq_errno());
    return false;
  }
  if (zmq_connect(socket_, options.endpoint.c_str()) != 0) {
    *why = "cannot connect to host endpoint '" + options.endpoint + "': " + zmq_strerror(zmq_errno());
    return false;
  }
  next_expiry_check_ns_ = MonotonicNowNs();
  return true;
}

uint64_t Publisher::Publish(v1::Envelope* envelope, int64_t capture_ns, Admission admission) {
  const uint64_t sequence = next_sequence_++;
  stats_.messages_produced = sequence;
  wire::FillHeader(options_.unit_id, options_.boot_id, sequence, capture_ns != 0 ? capture_ns : wire::RealtimeNowNs(),
                   envelope->mutable_header());
  Entry entry{sequence, {}, MonotonicNowNs(), admission == kDroppable, false, 0};
  if (!wire::EncodeEnvelope(*envelope, &entry.bytes) ||
      (entry.droppable && droppable_bytes_ + entry.bytes.size() > options_.delivery.resend_buffer_bytes)) {
    ++stats_.messages_dropped;
    Abandon(sequence);
    return sequence;
  }
  if (entry.droppable) droppable_bytes_ += entry.bytes.size();
  stats_.buffer_bytes += entry.bytes.size();
  buffer_.push_back(std::move(entry));
  stats_.buffer_messages = buffer_.size();
  SendPending();
  return sequence;
}

void Publisher::Poll(int timeout_ms, int extra_fd, const MessageHandler& on_message) {
  zmq_pollitem_t items[3] = {};
  items[0].socket = socket_;
  items[0].events = ZMQ_POLLIN;
  if (stats_.connected && !buffer_.empty() && buffer_.back().sent_in_connection != connection_) {
    items[0].events |= ZMQ_POLLOUT;
  }
  items[1].socket = monitor_;
  items[1].events = ZMQ_POLLIN;
  int count = 2;
  if (extra_fd >= 0) {
    items[2].fd = extra_fd;
    items[2].events = ZMQ_POLLIN;
    count = 3;
  }
  zmq_poll(items, count, timeout_ms);
  HandleMonitor();
  HandleSocket(on_message);
  const int64_t now = MonotonicNowNs();
  if (now >= next_expiry_check_ns_) {
    Expire();
    next_expiry_check_ns_ = now + 50000000;
  }
  SendPending();
}

void Publisher::HandleMonitor() {
  for (;;) {
    zmq_msg_t event_msg, address_msg;
    zmq_msg_init(&event_msg);
    if (zmq_msg_recv(&event_msg, monitor_, ZMQ_DONTWAIT) < 0) {
      zmq_msg_close(&event_msg);
      return;
    }
    uint16_t event = 0;
    uint32_t value = 0;
    if (zmq_msg_size(&event_msg) >= 6) {
      std::memcpy(&event, zmq_msg_data(&event_msg), 2);
      std::memcpy(&value, static_cast<const uint8_t*>(zmq_msg_data(&event_msg)) + 2, 4);
    }
    const bool more = zmq_msg_more(&event_msg);
    zmq_msg_close(&event_msg);
    if (more) {
      zmq_msg_init(&address_msg);
      zmq_msg_recv(&address_msg, monitor_, 0);
      zmq_msg_close(&address_msg);
    }
    switch (event) {
      case ZMQ_EVENT_CONNECTED:
        tcp_connected_ = true;
        break;
      case ZMQ_EVENT_HANDSHAKE_SUCCEEDED:
        OnHandshake();
        break;
      case ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL:
      case ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL:
      case ZMQ_EVENT_HANDSHAKE_FAILED_AUTH:
        tcp_connected_ = false;
        HandshakeFailed(HandshakeEventText(event, value));
        break;
      case ZMQ_EVENT_DISCONNECTED:
        if (stats_.connected) {
          stats_.connected = false;
          LC_LOG(kLog, Info) << "unit " << options_.unit_id << ": connection to " << options_.endpoint
                             << " lost after sequence " << (next_sequence_ - 1) << "; holding " << buffer_.size()
                             << " messages for resending";
        } else if (tcp_connected_) {
          HandshakeFailed(
              "the host closed the connection during the handshake (wrong host public key, or this "
              "unit's key is not allowed)");
        }
        tcp_connected_ = false;
        break;
      default:
        break;
    }
  }
}

void Publisher::HandshakeFailed(const std::string& reason) {
  ++stats_.handshake_failures;
  stats_.last_handshake_error = reason;
  static RateLimiter limiter(std::chrono::milliseconds(5000));
  uint64_t suppressed = 0;
  if (limiter.Allow(&suppressed)) {
    LC_LOG(kLog, Warning) << "unit " << options_.unit_id << ": handshake with " << options_.endpoint
                          << " failed: " << reason
                          << (suppressed ? " (" + std::to_string(suppressed) + " more since the last report)" : "");
  }
}

void Publisher::OnHandshake() {
  ++connection_;
  ++stats_.handshakes;
  if (stats_.handshakes > 1) ++stats_.reconnects;
  stats_.connected = true;
  tcp_connected_ = false;
  // Resend everything unreceipted, after a fresh hello.
  cursor_ = stats_.receipted_through + 1;
  v1::Envelope hello;
  if (options_.make_hello) *hello.mutable_hello() = options_.make_hello();
  FillAbandoned(hello.mutable_hello()->mutable_abandoned());
  hello_pending_ = next_sequence_;  // SendPending sends the pending hello before anything else
  Publish(&hello, 0, kAlwaysAdmit);
  LC_LOG(kLog, Info) << "unit " << options_.unit_id << ": connected to " << options_.endpoint << " (handshake "
                     << stats_.handshakes << "), resending " << buffer_.size() - 1 << " unreceipted messages";
  SendPending();
}

void Publisher::HandleSocket(const MessageHandler& on_message) {
  for (;;) {
    zmq_msg_t msg;
    zmq_msg_init(&msg);
    if (zmq_msg_recv(&msg, socket_, ZMQ_DONTWAIT) < 0) {
      zmq_msg_close(&msg);
      return;
    }
    v1::Envelope envelope;
    std::string why;
    const wire::DecodeStatus status = wire::DecodeEnvelope(zmq_msg_data(&msg), zmq_msg_size(&msg), &envelope, &why);
    zmq_msg_close(&msg);
    received_.Count(status);
    if (status == wire::DecodeStatus::kOk && envelope.has_receipt()) {
      OnReceipt(envelope.receipt());
    } else if (on_message) {
      on_message(status, envelope, why);
    }
  }
}

void Publisher::OnReceipt(const v1::Receipt& receipt) {
  if (receipt.boot_id() != options_.boot_id) return;  // for an earlier run of this unit
  ++stats_.receipts;
  const uint64_t through = std::min(receipt.through_sequence(), next_sequence_ - 1);
  if (through <= stats_.receipted_through) return;
  stats_.receipted_through = through;
  while (!buffer_.empty() && buffer_.front().sequence <= through) {
    const Entry& e = buffer_.front();
    stats_.buffer_bytes -= e.bytes.size();
    if (e.droppable) droppable_bytes_ -= e.bytes.size();
    buffer_.pop_front();
  }
  stats_.buffer_messages = buffer_.size();
  while (!abandoned_.empty() && abandoned_.front().second <= through) abandoned_.erase(abandoned_.begin());
  if (!abandoned_.empty() && abandoned_.front().first <= through) abandoned_.front().first = through + 1;
  cursor_ = std::max(cursor_, through + 1);
}

void Publisher::Expire() {
  const int64_t max_age_ns = static_cast<int64_t>(options_.delivery.resend_buffer_seconds * 1e9);
  const int64_t now = MonotonicNowNs();
  while (!buffer_.empty() && now - buffer_.front().made_mono_ns > max_age_ns) {
    const Entry& e = buffer_.front();
    if (e.sent) {
      ++stats_.messages_unconfirmed;
    } else {
      ++stats_.messages_dropped;
    }
    stats_.buffer_bytes -= e.bytes.size();
    if (e.droppable) droppable_bytes_ -= e.bytes.size();
    const uint64_t sequence = e.sequence;
    buffer_.pop_front();
    Abandon(sequence);
  }
  stats_.buffer_messages = buffer_.size();
}

void Publisher::Abandon(uint64_t sequence) {
  // Insert [sequence, sequence] into the ascending, disjoint ranges, merging neighbours.
  auto it = std::lower_bound(abandoned_.begin(), abandoned_.end(), sequence,
                             [](const std::pair<uint64_t, uint64_t>& r, uint64_t s) { return r.second < s; });
  if (it != abandoned_.end() && it->first <= sequence) return;  // already inside
  const bool join_previous = it != abandoned_.begin() && std::prev(it)->second + 1 == sequence;
  const bool join_next = it != abandoned_.end() && it->first == sequence + 1;
  if (join_previous && join_next) {
    std::prev(it)->second = it->second;
    abandoned_.erase(it);
  } else if (join_previous) {
    std::prev(it)->second = sequence;
  } else if (join_next) {
    it->first = sequence;
  } else {
    abandoned_.insert(it, {sequence, sequence});
  }
}

void Publisher::FillAbandoned(google::protobuf::RepeatedPtrField<v1::SequenceRange>* out) const {
  out->Clear();
  for (const auto& [first, last] : abandoned_) {
    v1::SequenceRange* r = out->Add();
    r->set_first(first);
    r->set_last(last);
  }
}

bool Publisher::SendBytes(const std::string& bytes) {
  return zmq_send(socket_, bytes.data(), bytes.size(), ZMQ_DONTWAIT) >= 0;
}

void Publisher::SendPending() {
  if (!stats_.connected) return;
  const auto find = [this](uint64_t sequence) {
    return std::lower_bound(buffer_.begin(), buffer_.end(), sequence,
                            [](const Entry& e, uint64_t s) { return e.sequence < s; });
  };
  const auto mark = [this](Entry& e) {
    if (e.sent) {
      ++stats_.messages_resent;
    } else {
      ++stats_.messages_sent;
    }
    e.sent = true;
    e.sent_in_connection = connection_;
  };
  if (hello_pending_ != 0) {
    auto hello = find(hello_pending_);
    if (hello == buffer_.end() || hello->sequence != hello_pending_) {
      if (hello_pending_ >= next_sequence_) return;  // not produced yet
    } else {
      if (!SendBytes(hello->bytes)) return;
      mark(*hello);
    }
    hello_pending_ = 0;
  }
  for (auto it = find(cursor_); it != buffer_.end(); ++it) {
    if (it->sent_in_connection != connection_) {
      if (!SendBytes(it->bytes)) return;  // ZeroMQ cannot take more now (no pipe yet, or the HWM): later
      mark(*it);
    }
    cursor_ = it->sequence + 1;
  }
}

bool Publisher::AllSettled() const { return buffer_.empty(); }

void Publisher::Close() {
  if (socket_ != nullptr) {
    zmq_socket_monitor(socket_, nullptr, 0);
    zmq_close(socket_);
    socket_ = nullptr;
  }
  if (monitor_ != nullptr) {
    zmq_close(monitor_);
    monitor_ = nullptr;
  }
  if (context_ != nullptr) {
    zmq_ctx_term(context_);
    context_ = nullptr;
  }
}

}  // namespace lightcap::edge
