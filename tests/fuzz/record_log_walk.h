// The reference for the session-log readers: an independent, naive walk of the documented framing and resync rule
// (common/wire/record_log.h: magic, then u32 length | u32 crc32c | payload; past a header that is not a valid
// record, the next offset holding a valid record of 1..kMaxRecordBytes payload bytes — each candidate's CRC
// computed afresh here, not from prefix CRCs as the reader does). Used by the fuzz target and the damage tests.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "common/wire/record_log.h"
#include "tests/fuzz/record_log_input.h"

namespace lightcap::fuzz {

struct LogWalk {
  bool bad_magic = false;
  std::vector<std::string> records;  // valid payloads in file order
  uint64_t corrupt = 0;              // damaged regions skipped, each followed by a valid record
  uint64_t damaged = 0;              // their bytes
  uint64_t torn = 0;                 // from the first damaged header with no valid record after it to the end
};

// A valid record at `at`: a length of at most kMaxRecordBytes (and not 0 when resynchronising) that fits, and
// the payload's CRC32C.
inline bool RecordAt(const std::string& file, size_t at, bool allow_empty) {
  if (file.size() - at < 8) return false;
  const uint32_t length = GetU32(file, at);
  if (length > wire::kMaxRecordBytes || length > file.size() - at - 8 || (length == 0 && !allow_empty)) return false;
  return wire::Crc32c(file.data() + at + 8, length) == GetU32(file, at + 4);
}

inline LogWalk Walk(const std::string& file) {
  LogWalk w;
  if (file.size() < 8 || std::memcmp(file.data(), wire::kRecordLogMagic, 8) != 0) {
    w.bad_magic = true;
    return w;
  }
  for (size_t at = 8; at < file.size();) {
    if (RecordAt(file, at, true)) {
      w.records.push_back(file.substr(at + 8, GetU32(file, at)));
      at += 8 + size_t{GetU32(file, at)};
      continue;
    }
    size_t next = at + 1;
    while (next < file.size() && !RecordAt(file, next, false)) ++next;
    if (next >= file.size()) {
      w.torn = file.size() - at;  // no valid record after this header
      break;
    }
    ++w.corrupt;
    w.damaged += next - at;
    at = next;
  }
  return w;
}

}  // namespace lightcap::fuzz
