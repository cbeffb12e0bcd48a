// lightcap-test-receiver: the host end of the delivery protocol for the edge tests (docs/wire.md "Delivery").
//
// Binds a ROUTER (CURVE server with a ZAP allow-list when keys are given: common/net/zap.h), writes every new
// message it receives to a session log (common/wire/record_log.h: length + CRC32C per record, appended with
// write(2), so kill -9 loses no complete record), drops duplicates, keeps the receipt watermark per (unit, boot) —
// resumed from the log after a restart — and sends Receipts. With --commands it sends a fixed list of commands
// after a unit's first hello (tests/edge/edge_daemon_test.cc says which); with --set-mode MODE[:N] one SetMode
// (idle, calibration, tracking; pattern every Nth frame) after each unit's first hello; with --arrivals FILE it
// appends a line "unit_id sequence arrival_ns" (CLOCK_REALTIME when received) for every message it records.
//
//   lightcap-test-receiver --log FILE --endpoint-file FILE [--bind tcp://127.0.0.1:*]
//                          [--server-secret host.key --allow unit.pub ...] [--receipt-ms 20] [--commands]
//                          [--set-mode tracking:5] [--arrivals FILE]
#include <signal.h>
#include <zmq.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/base/error.h"
#include "common/io/text_file.h"
#include "common/net/curve.h"
#include "common/net/zap.h"
#include "common/wire/envelope.h"
#include "common/wire/record_log.h"

namespace {

using lightcap::v1::Envelope;
namespace wire = lightcap::wire;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

[[noreturn]] void Die(const std::string& message) {
  std::fprintf(stderr, "lightcap-test-receiver: %s\n", message.c_str());
  std::exit(2);
}


struct Stream {
  uint64_t through = 0;
  std::set<uint64_t> settled_above;  // received or abandoned, > through
  std::string identity;
  bool receipt_due = false;
  uint64_t receipted = 0;
};

class Receiver {
 public:
  // Applies one message to the watermark; false for a duplicate.
  bool Accept(const Envelope& e) {
    Stream& s = streams_[{e.header().unit_id(), e.header().boot_id()}];
    const uint64_t seq = e.header().sequence();
    if (seq <= s.through || s.settled_above.count(seq) != 0) return false;
    s.settled_above.insert(seq);
    const auto* ranges = e.has_hello()       ? &e.hello().abandoned()
                         : e.has_heartbeat() ? &e.heartbeat().abandoned()
                                             : nullptr;
    if (ranges != nullptr) {
      for (const lightcap::v1::SequenceRange& r : *ranges) {
        for (uint64_t a = std::max(r.first(), s.through + 1); a <= r.last(); ++a) s.settled_above.insert(a);
      }
    }
    while (!s.settled_above.empty() && *s.settled_above.begin() == s.through + 1) {
      s.settled_above.erase(s.settled_above.begin());
      ++s.through;
    }
    if (e.has_hello()) s.receipt_due = true;
    return true;
  }
  Stream& StreamOf(const Envelope& e) { return streams_[{e.header().unit_id(), e.header().boot_id()}]; }
  std::map<std::pair<std::string, uint64_t>, Stream>& streams() { return streams_; }

 private:
  std::map<std::pair<std::string, uint64_t>, Stream> streams_;
};

void SendEnvelope(void* router, const std::string& identity, Envelope* e, uint64_t* sequence, uint64_t boot_id) {
  wire::FillHeader("receiver", boot_id, ++*sequence, 0, e->mutable_header());
  std::string bytes;
  if (!wire::EncodeEnvelope(*e, &bytes)) return;
  zmq_send(router, identity.data(), identity.size(), ZMQ_SNDMORE);
  zmq_send(router, bytes.data(), bytes.size(), 0);
}

void SendRaw(void* router, const std::string& identity, const std::string& bytes) {
  zmq_send(router, identity.data(), identity.size(), ZMQ_SNDMORE);
  zmq_send(router, bytes.data(), bytes.size(), 0);
}

// The --commands list, answered by the unit with acks 1, 2, 4, 5 (3 is malformed: no ack, counted as rejected).
void SendCommands(void* router, const std::string& identity, uint64_t* sequence, uint64_t boot_id) {
  Envelope set_mode;
  set_mode.mutable_command()->set_command_id(1);
  set_mode.mutable_command()->mutable_set_mode()->set_mode(lightcap::v1::MODE_CALIBRATION);
  SendEnvelope(router, identity, &set_mode, sequence, boot_id);
  Envelope exposure;
  exposure.mutable_command()->set_command_id(2);
  exposure.mutable_command()->mutable_set_exposure()->set_auto_exposure(false);
  exposure.mutable_command()->mutable_set_exposure()->set_exposure_us(5000);
  exposure.mutable_command()->mutable_set_exposure()->set_analogue_gain(2.0);
  SendEnvelope(router, identity, &exposure, sequence, boot_id);
  SendRaw(router, identity, "this is not a protobuf Envelope \xff\xff\xff");
  Envelope thresholds;  // min > max: parses, fails validation
  thresholds.mutable_command()->set_command_id(4);
  thresholds.mutable_command()->mutable_set_thresholds()->set_min_marker_area_px(50);
  thresholds.mutable_command()->mutable_set_thresholds()->set_max_marker_area_px(10);
  SendEnvelope(router, identity, &thresholds, sequence, boot_id);
  Envelope other;
  other.mutable_command()->set_command_id(5);
  other.mutable_command()->set_target_unit_id("some-other-unit");
  other.mutable_command()->mutable_set_mode()->set_mode(lightcap::v1::MODE_IDLE);
  SendEnvelope(router, identity, &other, sequence, boot_id);
}

// --set-mode MODE[:N]: command 1, SetMode{MODE, pattern_every_nth_frame N}.
void SendSetMode(void* router, const std::string& identity, const std::string& spec, uint64_t* sequence,
                 uint64_t boot_id) {
  const std::string name = spec.substr(0, spec.find(':'));
  const uint32_t every_nth = spec.find(':') == std::string::npos ? 0u : std::stoul(spec.substr(spec.find(':') + 1));
  const lightcap::v1::Mode mode = name == "idle"          ? lightcap::v1::MODE_IDLE
                                  : name == "calibration" ? lightcap::v1::MODE_CALIBRATION
                                  : name == "tracking"    ? lightcap::v1::MODE_TRACKING
                                                          : lightcap::v1::MODE_UNSPECIFIED;
  if (mode == lightcap::v1::MODE_UNSPECIFIED) Die("--set-mode: unknown mode '" + name + "'");
  Envelope e;
  e.mutable_command()->set_command_id(1);
  e.mutable_command()->mutable_set_mode()->set_mode(mode);
  e.mutable_command()->mutable_set_mode()->set_pattern_every_nth_frame(every_nth);
  SendEnvelope(router, identity, &e, sequence, boot_id);
}

}  // namespace

static int Run(int argc, char** argv) {
  std::string log_path, endpoint_file, bind = "tcp://127.0.0.1:*", server_secret;
  std::set<std::string> allowed;
  int receipt_ms = 20;
  bool commands = false;
  std::string set_mode, arrivals_path;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) Die(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--log")
      log_path = value();
    else if (arg == "--endpoint-file")
      endpoint_file = value();
    else if (arg == "--bind")
      bind = value();
    else if (arg == "--server-secret")
      server_secret = lightcap::net::ReadCurveKey(value(), lightcap::net::CurveKeyKind::kSecret);
    else if (arg == "--allow")
      allowed.insert(lightcap::net::ReadCurveKey(value(), lightcap::net::CurveKeyKind::kPublic));
    else if (arg == "--receipt-ms")
      receipt_ms = std::stoi(value());
    else if (arg == "--commands")
      commands = true;
    else if (arg == "--set-mode")
      set_mode = value();
    else if (arg == "--arrivals")
      arrivals_path = value();
    else
      Die("unknown option " + arg);
  }
  if (log_path.empty() || endpoint_file.empty()) Die("--log and --endpoint-file are required");
  signal(SIGTERM, OnSignal);
  signal(SIGINT, OnSignal);

  // Resume: the watermarks from what the log already holds.
  Receiver receiver;
  if (std::filesystem::exists(log_path)) {
    wire::RecordReader reader;
    std::string why, payload;
    if (!reader.Open(log_path, &why)) Die(why);
    while (reader.Next(&payload)) {
      Envelope e;
      if (wire::DecodeEnvelope(payload.data(), payload.size(), &e) == wire::DecodeStatus::kOk) receiver.Accept(e);
    }
  }
  wire::RecordWriter writer;
  std::string why;
  if (!writer.Open(log_path, wire::FsyncPolicy{0, 0}, &why)) Die(why);

  void* context = zmq_ctx_new();
  // With keys: CURVE clients whose public key is allowed pass (user id = their Z85 key), others are refused.
  std::unique_ptr<lightcap::net::ZapAuthenticator> zap;
  if (!server_secret.empty()) zap = std::make_unique<lightcap::net::ZapAuthenticator>(context, allowed);
  void* router = zmq_socket(context, ZMQ_ROUTER);
  int one = 1, linger = 0;
  zmq_setsockopt(router, ZMQ_ROUTER_HANDOVER, &one, sizeof one);
  zmq_setsockopt(router, ZMQ_LINGER, &linger, sizeof linger);
  if (!server_secret.empty()) {
    zmq_setsockopt(router, ZMQ_CURVE_SERVER, &one, sizeof one);
    zmq_setsockopt(router, ZMQ_CURVE_SECRETKEY, server_secret.c_str(), 41);
  }
  // Binding again right after a kill -9 of the previous receiver: retry briefly.
  int rc = -1;
  for (int attempt = 0; attempt < 50 && rc != 0; ++attempt) {
    rc = zmq_bind(router, bind.c_str());
    if (rc != 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (rc != 0) Die("cannot bind " + bind + ": " + zmq_strerror(zmq_errno()));
  char endpoint[256];
  size_t endpoint_size = sizeof endpoint;
  zmq_getsockopt(router, ZMQ_LAST_ENDPOINT, endpoint, &endpoint_size);
  lightcap::WriteTextFileAtomically(endpoint_file, std::string(endpoint) + "\n");

  std::ofstream arrivals;
  if (!arrivals_path.empty()) {
    arrivals.open(arrivals_path, std::ios::app);
    if (!arrivals) Die("cannot write " + arrivals_path);
  }
  const uint64_t boot_id = wire::NewBootId();
  uint64_t sequence = 0, accepted = 0, duplicates = 0, malformed = 0;
  std::set<std::pair<std::string, uint64_t>> commanded;
  auto next_receipts = std::chrono::steady_clock::now();
  while (!g_stop) {
    zmq_pollitem_t item{router, 0, ZMQ_POLLIN, 0};
    zmq_poll(&item, 1, 10);
    for (;;) {
      zmq_msg_t id, body;
      zmq_msg_init(&id);
      if (zmq_msg_recv(&id, router, ZMQ_DONTWAIT) < 0) {
        zmq_msg_close(&id);
        break;
      }
      const std::string identity(static_cast<const char*>(zmq_msg_data(&id)), zmq_msg_size(&id));
      zmq_msg_close(&id);
      zmq_msg_init(&body);
      zmq_msg_recv(&body, router, 0);
      const int64_t arrival_ns = wire::RealtimeNowNs();
      Envelope e;
      const wire::DecodeStatus status = wire::DecodeEnvelope(zmq_msg_data(&body), zmq_msg_size(&body), &e);
      if (status != wire::DecodeStatus::kOk) {
        ++malformed;
      } else if (receiver.Accept(e)) {
        ++accepted;
        if (!writer.Append(zmq_msg_data(&body), zmq_msg_size(&body), &why)) Die(why);
        if (arrivals.is_open()) {
          arrivals << e.header().unit_id() << ' ' << e.header().sequence() << ' ' << arrival_ns << '\n' << std::flush;
        }
        Stream& s = receiver.StreamOf(e);
        s.identity = identity;
        if ((commands || !set_mode.empty()) && e.has_hello() &&
            commanded.insert({e.header().unit_id(), e.header().boot_id()}).second) {
          if (commands) SendCommands(router, identity, &sequence, boot_id);
          if (!set_mode.empty()) SendSetMode(router, identity, set_mode, &sequence, boot_id);
        }
      } else {
        ++duplicates;
        receiver.StreamOf(e).identity = identity;
      }
      zmq_msg_close(&body);
    }
    const auto now = std::chrono::steady_clock::now();
    const bool periodic = now >= next_receipts;
    if (periodic) next_receipts = now + std::chrono::milliseconds(receipt_ms);
    for (auto& [key, s] : receiver.streams()) {
      if (s.identity.empty() || !(s.receipt_due || (periodic && s.through != s.receipted))) continue;
      Envelope receipt;
      receipt.mutable_receipt()->set_boot_id(key.second);
      receipt.mutable_receipt()->set_through_sequence(s.through);
      SendEnvelope(router, s.identity, &receipt, &sequence, boot_id);
      s.receipted = s.through;
      s.receipt_due = false;
    }
  }
  std::fprintf(stderr, "lightcap-test-receiver: accepted %llu, duplicates %llu, malformed %llu\n",
               static_cast<unsigned long long>(accepted), static_cast<unsigned long long>(duplicates),
               static_cast<unsigned long long>(malformed));
  if (zap) {
    std::fprintf(stderr, "lightcap-test-receiver: ZAP accepted %llu, refused %llu\n",
                 static_cast<unsigned long long>(zap->accepted()), static_cast<unsigned long long>(zap->refused()));
  }
  zmq_close(router);
  zap.reset();  // its socket closed before the context ends
  zmq_ctx_term(context);
  return 0;
}

// Bad keys, an unbindable ZAP endpoint or an unwritable endpoint file: one line, exit 2.
int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const lightcap::InputError& e) {
    Die(e.what());
  }
}
