// The unit's end of the wire: one ZeroMQ DEALER socket to the host, sequence numbers, the bounded resend buffer,
// receipts, reconnect detection and CURVE (docs/wire.md "Delivery", docs/edge.md "Delivery").
//
// Single-threaded: one thread (the unit's network thread) owns a Publisher and calls every method.
//
//   Publisher publisher;
//   if (!publisher.Open(options, &why)) ...;
//   publisher.Publish(&envelope, capture_ns, Publisher::kDroppable);   // features
//   publisher.Poll(50, event_fd, on_message);                           // socket, monitor, receipts, commands
//
// Delivery in short: every message gets the next sequence and goes into the resend buffer; it is sent at once
// when a host connection is up (ZMQ_IMMEDIATE: nothing queues inside ZeroMQ without one). The host's Receipt
// {boot_id, through_sequence} frees everything up to through_sequence. After every completed handshake the unit
// sends a fresh UnitHello first, then everything still unreceipted, in sequence order (the host drops duplicates).
// Bounds: a feature that would take the buffer over resend_buffer_bytes is dropped (never sent, counted in
// messages_dropped; tail drop, so everything older is still resent); control messages (hello, heartbeat, ack)
// are always admitted; anything older than resend_buffer_seconds is discarded (messages_dropped if never sent,
// messages_unconfirmed if sent). Every sequence the unit gives up on is listed in the next UnitHello/Heartbeat's
// `abandoned` ranges, so the host's receipt watermark never waits for it.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/wire/envelope.h"
#include "edge/config/edge_config.h"
#include "proto/lightcap/v1/wire.pb.h"

namespace lightcap::edge {

struct PublisherOptions {
  std::string unit_id;
  uint64_t boot_id = 0;
  std::string endpoint;           // the host's, e.g. tcp://studio-host:7700
  std::optional<CurveKeys> keys;  // nullopt = plaintext (edge.yaml `curve: none`)
  DeliveryConfig delivery;
  // Called after every completed handshake for the hello's content (header and abandoned ranges are filled in).
  std::function<v1::UnitHello()> make_hello;
};

// Counters since Open (monotonic) and the current buffer state.
struct DeliveryStats {
  uint64_t messages_produced = 0;     // sequences handed out (= the last sequence)
  uint64_t messages_sent = 0;         // first sends
  uint64_t messages_resent = 0;       // sends after a reconnect of a message sent before
  uint64_t messages_dropped = 0;      // never sent: over the byte bound, or expired unsent
  uint64_t messages_unconfirmed = 0;  // sent, expired before a receipt
  uint64_t reconnects = 0;            // completed handshakes after the first
  uint64_t handshakes = 0;            // completed handshakes
  uint64_t handshake_failures = 0;
  uint64_t receipts = 0;
  uint64_t receipted_through = 0;  // the host's latest receipt watermark
  size_t buffer_messages = 0;
  size_t buffer_bytes = 0;
  bool connected = false;
  std::string last_handshake_error;  // one line, "" until a handshake fails
};

class Publisher {
 public:
  enum Admission { kDroppable, kAlwaysAdmit };

  Publisher();
  ~Publisher();
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  // Creates the socket (routing id = unit_id, CURVE client when keys are given), its monitor, and connects.
  [[nodiscard]] bool Open(const PublisherOptions& options, std::string* why);

  // Gives *envelope the next sequence (header filled: capture_ns for features, now otherwise), buffers it and
  // sends it when connected. Returns the sequence (also for a message dropped at once).
  uint64_t Publish(v1::Envelope* envelope, int64_t capture_ns, Admission admission);

  // Waits at most timeout_ms for the socket, the monitor or extra_fd (-1 = none; a readable fd only ends the
  // wait, the caller reads it). Handles monitor events, receipts, expiry and sending; every other message from
  // the host goes to on_message with its decode status (malformed ones too; `why` says what is wrong).
  using MessageHandler = std::function<void(wire::DecodeStatus, const v1::Envelope&, const std::string& why)>;
  void Poll(int timeout_ms, int extra_fd, const MessageHandler& on_message);

  // The abandoned ranges above the receipt watermark (what the next hello/heartbeat lists).
  void FillAbandoned(google::protobuf::RepeatedPtrField<v1::SequenceRange>* out) const;

  // True when every produced message is receipted or abandoned.
  bool AllSettled() const;
  const DeliveryStats& stats() const { return stats_; }
  const wire::WireCounters& received() const { return received_; }
  void Close();

 private:
  struct Entry {
    uint64_t sequence;
    std::string bytes;
    int64_t made_mono_ns;
    bool droppable;
    bool sent;
    uint64_t sent_in_connection;  // connection number of the last send (0 = never)
  };

  void HandleMonitor();
  void HandleSocket(const MessageHandler& on_message);
  void OnHandshake();
  void OnReceipt(const v1::Receipt& receipt);
  void Expire();
  void SendPending();
  bool SendBytes(const std::string& bytes);
  void Abandon(uint64_t sequence);
  void HandshakeFailed(const std::string& reason);

  PublisherOptions options_;
  void* context_ = nullptr;
  void* socket_ = nullptr;
  void* monitor_ = nullptr;
  DeliveryStats stats_;
  wire::WireCounters received_;
  std::deque<Entry> buffer_;
  size_t droppable_bytes_ = 0;
  uint64_t next_sequence_ = 1;
  uint64_t cursor_ = 1;         // the next sequence to send on this connection
  uint64_t connection_ = 0;     // number of the current connection (handshakes so far)
  uint64_t hello_pending_ = 0;  // sequence of the hello to send before anything else (0 = none)
  bool tcp_connected_ = false;  // TCP up, handshake not yet done
  std::vector<std::pair<uint64_t, uint64_t>> abandoned_;  // ascending, disjoint, above receipted_through
  int64_t next_expiry_check_ns_ = 0;
};

}  // namespace lightcap::edge
