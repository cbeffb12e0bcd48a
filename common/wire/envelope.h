// Wire helpers: encode, decode and validate lightcap.v1 Envelopes; malformed input is classified, never trusted.
//
// Every ZeroMQ message frame on the wire is one serialized lightcap.v1.Envelope (docs/wire.md). A receiver calls
// DecodeEnvelope() and, for anything but kOk, counts the message under its status in a WireCounters and drops it.
// Nothing here throws or allocates beyond the decoded message.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "proto/lightcap/v1/wire.pb.h"

namespace lightcap::wire {

// Schema version this build speaks (Header.schema_version).
inline constexpr uint32_t kSchemaVersion = 1;
// Largest message accepted (bytes): a 4056×3040 frame's features are a few kB; 4 MiB leaves ample room.
inline constexpr size_t kMaxMessageBytes = 4u << 20;

enum class DecodeStatus : int {
  kOk = 0,
  kEmpty,               // zero bytes
  kTooLarge,            // > kMaxMessageBytes
  kParseError,          // not a protobuf Envelope
  kMissingHeader,       // no header
  kWrongSchemaVersion,  // header.schema_version != kSchemaVersion
  kEmptyUnitId,         // header.unit_id empty
  kZeroSequence,        // header.sequence == 0 (sequences start at 1)
  kNoPayload,           // payload oneof not set
  kInvalidPayload,      // payload fails its checks (non-finite numbers, odd xy count, …)
  kCount                // number of statuses (array size)
};

// Stable lower-case name, e.g. "wrong_schema_version" (used in logs, status files and metrics).
const char* DecodeStatusName(DecodeStatus status);

// Parses and validates one message. On kOk, *out holds it; otherwise *out is unspecified and *why (if given)
// gets a one-line reason such as "feature frame: pattern xy has 175 values (odd)".
[[nodiscard]] DecodeStatus DecodeEnvelope(const void* data, size_t size, v1::Envelope* out,
                                          std::string* why = nullptr);

// Checks a message already in memory (what DecodeEnvelope checks after parsing). Senders run it in tests.
[[nodiscard]] DecodeStatus ValidateEnvelope(const v1::Envelope& envelope, std::string* why = nullptr);

// Serializes into *bytes (cleared first). False only if protobuf refuses (e.g. > 2 GiB).
[[nodiscard]] bool EncodeEnvelope(const v1::Envelope& envelope, std::string* bytes);

// Fills a header with this schema version and send time = now.
void FillHeader(const std::string& unit_id, uint64_t boot_id, uint64_t sequence, int64_t capture_timestamp_ns,
                v1::Header* header);

// CLOCK_REALTIME now, in nanoseconds since the Unix epoch (DESIGN §3).
int64_t RealtimeNowNs();

// A random 64-bit boot id (non-zero), drawn from the OS.
uint64_t NewBootId();

// Messages received, by decode status.
struct WireCounters {
  std::array<uint64_t, static_cast<size_t>(DecodeStatus::kCount)> by_status{};
  void Count(DecodeStatus status) { ++by_status[static_cast<size_t>(status)]; }
  uint64_t accepted() const { return by_status[0]; }
  uint64_t dropped() const;  // every status but kOk
  // "accepted 120, dropped 3 (parse_error 2, empty_unit_id 1)".
  std::string Summary() const;
};

}  // namespace lightcap::wire
