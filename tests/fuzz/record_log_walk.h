// The reference for the session-log readers: an independent, plain walk of the documented framing and resync rule
// (common/wire/record_log.h: magic, then u32 length | u32 crc32c | payload; past a header that is not a valid
// record, the next offset holding a valid record of 1..kMaxRecordBytes payload bytes, every offset tried in turn).
// Used by the fuzz target and the damage tests.
//
// Its CRC-32C is its own (RangeCrc: bit by bit, no table, no checkpoints, no square-and-multiply shifts as in the
// reader), and the CRC of any candidate's payload costs O(32) instead of O(length), so the walk is linear in the
// file: computing each candidate's CRC afresh made the fuzz target quadratic (49 k runs per 60 s).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "common/wire/record_log.h"
#include "tests/fuzz/record_log_input.h"

namespace lightcap::fuzz {

// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78, init and final xor ~0) of any range of one file.
//
// With z(k) the register after file[0, k) started from 0 (no init, no final xor) and M the register's map for one
// zero byte (M(r) = r·x^8 mod P in the reflected representation), the register over [a, b) started from r0 is
// M^(b−a)(r0) ^ z(b) ^ M^(b−a)(z(a)) (the update is linear over GF(2)), so
//   Crc32c(file[a, b)) = ~(z(b) ^ MulModP(~0 ^ z(a), x^(8(b−a)) mod P)),
// with x^(8m) mod P tabled for every m by applying M to x^0 (= bit 31) m times. O(n) to build, O(32) a range.
class RangeCrc {
 public:
  static constexpr uint32_t kPolynomial = 0x82F63B78u;

  explicit RangeCrc(const std::string& file) : z_(file.size() + 1), x8_(file.size() + 1) {
    z_[0] = 0;
    x8_[0] = 1u << 31;  // x^0
    for (size_t k = 0; k < file.size(); ++k) {
      z_[k + 1] = Step(z_[k], static_cast<unsigned char>(file[k]));
      x8_[k + 1] = Step(x8_[k], 0);
    }
  }

  uint32_t Crc(size_t begin, size_t end) const { return ~(z_[end] ^ MulModP(~0u ^ z_[begin], x8_[end - begin])); }

 private:
  static uint32_t Step(uint32_t r, unsigned char byte) {
    r ^= byte;
    for (int bit = 0; bit < 8; ++bit) r = (r & 1u) ? (r >> 1) ^ kPolynomial : r >> 1;
    return r;
  }
  // a·b mod P, reflected (bit 31 is x^0).
  static uint32_t MulModP(uint32_t a, uint32_t b) {
    uint32_t product = 0;
    for (uint32_t m = 1u << 31; m != 0; m >>= 1) {
      if ((a & m) != 0) product ^= b;
      b = (b & 1u) ? (b >> 1) ^ kPolynomial : b >> 1;
    }
    return product;
  }

  std::vector<uint32_t> z_;   // z(k), k = 0..n
  std::vector<uint32_t> x8_;  // x^(8m) mod P, m = 0..n
};

struct LogWalk {
  bool bad_magic = false;
  std::vector<std::string> records;  // valid payloads in file order
  uint64_t corrupt = 0;              // damaged regions skipped, each followed by a valid record
  uint64_t damaged = 0;              // their bytes
  uint64_t torn = 0;                 // from the first damaged header with no valid record after it to the end
};

// A valid record at `at`: a length of at most kMaxRecordBytes (and not 0 when resynchronising) that fits, and
// the payload's CRC32C.
inline bool RecordAt(const std::string& file, const RangeCrc& crc, size_t at, bool allow_empty) {
  if (file.size() - at < 8) return false;
  const uint32_t length = GetU32(file, at);
  if (length > wire::kMaxRecordBytes || length > file.size() - at - 8 || (length == 0 && !allow_empty)) return false;
  return crc.Crc(at + 8, at + 8 + length) == GetU32(file, at + 4);
}

inline LogWalk Walk(const std::string& file) {
  LogWalk w;
  if (file.size() < 8 || std::memcmp(file.data(), wire::kRecordLogMagic, 8) != 0) {
    w.bad_magic = true;
    return w;
  }
  const RangeCrc crc(file);
  for (size_t at = 8; at < file.size();) {
    if (RecordAt(file, crc, at, true)) {
      w.records.push_back(file.substr(at + 8, GetU32(file, at)));
      at += 8 + size_t{GetU32(file, at)};
      continue;
    }
    size_t next = at + 1;
    while (next < file.size() && !RecordAt(file, crc, next, false)) ++next;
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
