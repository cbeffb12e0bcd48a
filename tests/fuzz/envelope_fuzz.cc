// libFuzzer target: wire::DecodeEnvelope on arbitrary bytes (docs/wire.md "Fuzzing").
//
// Properties: no crash, leak or undefined behaviour; the status is one of DecodeStatus with a stable name; every
// refusal has a one-line reason; an accepted message validates again, and encoding it and decoding the bytes
// gives the same message (so what a receiver logs or forwards decodes the same way at the next hop).
#include <google/protobuf/util/message_differencer.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "common/wire/envelope.h"
#include "tests/fuzz/fuzz_check.h"

namespace wire = lightcap::wire;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  lightcap::v1::Envelope envelope;
  std::string why;
  const wire::DecodeStatus status = wire::DecodeEnvelope(data, size, &envelope, &why);
  FUZZ_CHECK(static_cast<int>(status) >= 0 && status < wire::DecodeStatus::kCount, "status out of range");
  FUZZ_CHECK(std::strcmp(wire::DecodeStatusName(status), "unknown") != 0, "status without a name");
  wire::WireCounters counters;
  counters.Count(status);
  FUZZ_CHECK(counters.accepted() + counters.dropped() == 1, "a message is counted once");
  if (status != wire::DecodeStatus::kOk) {
    FUZZ_CHECK(!why.empty(), "a refusal without a reason");
    FUZZ_CHECK(why.find('\n') == std::string::npos, "a reason of more than one line");
    return 0;
  }
  FUZZ_CHECK(wire::ValidateEnvelope(envelope) == wire::DecodeStatus::kOk, "accepted, then not valid");
  std::string bytes;
  FUZZ_CHECK(wire::EncodeEnvelope(envelope, &bytes), "an accepted message does not encode");
  lightcap::v1::Envelope again;
  FUZZ_CHECK(wire::DecodeEnvelope(bytes.data(), bytes.size(), &again, &why) == wire::DecodeStatus::kOk,
             "the re-encoded message is refused");
  // Every double of an accepted message is finite (validated), so field-wise equality is exact equality.
  FUZZ_CHECK(google::protobuf::util::MessageDifferencer::Equals(envelope, again), "the round trip changed it");
  return 0;
}
