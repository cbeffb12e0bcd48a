// Session log writer and reader with CRC32C per record, resynchronisation past damage and torn-tail recovery.
#include "common/wire/record_log.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <vector>

#include "common/wire/envelope.h"  // RealtimeNowNs

namespace lightcap::wire {
namespace {

constexpr size_t kHeaderBytes = 8;
constexpr uint32_t kCrcPolynomial = 0x82F63B78u;  // CRC-32C, reflected
constexpr uint64_t kCrcCheckpointBytes = 256;     // resync: a prefix CRC every this many bytes
constexpr size_t kScanChunkBytes = 64u << 10;     // resync: bytes read at a time

std::array<uint32_t, 256> MakeCrcTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ kCrcPolynomial : c >> 1;
    table[i] = c;
  }
  return table;
}

const std::array<uint32_t, 256>& CrcTable() {
  static const std::array<uint32_t, 256> table = MakeCrcTable();
  return table;
}

// Crc32c(data || byte) from Crc32c(data).
inline uint32_t CrcAddByte(uint32_t crc, unsigned char byte) {
  const uint32_t r = ~crc;
  return ~(CrcTable()[(r ^ byte) & 0xffu] ^ (r >> 8));
}

// Polynomials over GF(2) modulo the CRC-32C polynomial, reflected (bit 31 is x^0), as in zlib's crc32_combine.
uint32_t MultModP(uint32_t a, uint32_t b) {
  uint32_t product = 0;
  for (uint32_t m = 1u << 31; m != 0; m >>= 1) {
    if ((a & m) != 0) product ^= b;
    b = (b & 1u) ? (b >> 1) ^ kCrcPolynomial : b >> 1;
  }
  return product;
}

// x^(8·v·256^k) mod P for every byte v of a length, k = 0..3.
struct ByteShifts {
  uint32_t power[4][256];
};

const ByteShifts& Shifts() {
  static const ByteShifts shifts = [] {
    ByteShifts s{};
    uint32_t step = 1u << 23;  // x^8: one byte
    for (int k = 0; k < 4; ++k) {
      s.power[k][0] = 1u << 31;  // x^0
      for (int v = 1; v < 256; ++v) s.power[k][v] = MultModP(s.power[k][v - 1], step);
      step = MultModP(s.power[k][255], step);  // x^(8·256^(k+1))
    }
    return s;
  }();
  return shifts;
}

// For Crc32c(A || B) = ShiftCrc(Crc32c(A), |B|) ^ Crc32c(B) (CRC-32C's init and final xor cancel, as in zlib).
uint32_t ShiftCrc(uint32_t crc, uint32_t bytes) {
  const ByteShifts& s = Shifts();
  uint32_t x = MultModP(s.power[0][bytes & 0xffu], s.power[1][(bytes >> 8) & 0xffu]);
  x = MultModP(x, s.power[2][(bytes >> 16) & 0xffu]);
  x = MultModP(x, s.power[3][bytes >> 24]);
  return MultModP(x, crc);
}

void PutU32(uint32_t v, char* out) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>((v >> (8 * i)) & 0xffu);
}

uint32_t GetU32(const unsigned char* in) {
  return uint32_t{in[0]} | (uint32_t{in[1]} << 8) | (uint32_t{in[2]} << 16) | (uint32_t{in[3]} << 24);
}

int64_t MonotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string Errno(const std::string& what, const std::filesystem::path& path) {
  return what + " " + path.string() + ": " + std::strerror(errno);
}

bool WriteAll(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

// pread(2) of exactly size bytes; false on an error or a short file.
bool PreadAll(int fd, uint64_t at, void* out, size_t size) {
  auto* p = static_cast<char*>(out);
  while (size > 0) {
    const ssize_t n = ::pread(fd, p, size, static_cast<off_t>(at));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    at += static_cast<uint64_t>(n);
    size -= static_cast<size_t>(n);
  }
  return true;
}

// The tail [from, from + size) of the log open as fd is exactly what a writer killed mid-write leaves: the start
// of one record (fewer than 8 bytes, or a header with a length a record may have that runs past the end).
bool IsOneTornRecord(int fd, uint64_t from, uint64_t size) {
  if (size < kHeaderBytes) return true;
  unsigned char header[kHeaderBytes];
  if (!PreadAll(fd, from, header, kHeaderBytes)) return false;
  const uint32_t length = GetU32(header);
  return length <= kMaxRecordBytes && kHeaderBytes + length > size;
}

// Copies [from, from + size) of the log open as fd to a new `<path>.damaged-<unix_ns>`, fsyncs it and its folder.
bool SetAside(int fd, const std::filesystem::path& path, uint64_t from, uint64_t size,
              std::filesystem::path* copy, std::string* why) {
  int out = -1;
  for (int64_t ns = RealtimeNowNs(), attempt = 0; out < 0 && attempt < 100; ++attempt, ++ns) {
    *copy = path.string() + ".damaged-" + std::to_string(ns);
    out = ::open(copy->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (out < 0 && errno != EEXIST) break;
  }
  if (out < 0) {
    if (why != nullptr) *why = Errno("cannot create the copy of the damaged tail", *copy);
    copy->clear();
    return false;
  }
  std::vector<char> buffer(std::min<uint64_t>(size, 1u << 20));
  bool ok = true;
  for (uint64_t done = 0; ok && done < size;) {
    const size_t n = static_cast<size_t>(std::min<uint64_t>(buffer.size(), size - done));
    ok = PreadAll(fd, from + done, buffer.data(), n) && WriteAll(out, buffer.data(), n);
    done += n;
  }
  ok = ok && ::fsync(out) == 0;
  if (!ok && why != nullptr) *why = Errno("cannot copy the damaged tail of " + path.string() + " to", *copy);
  ::close(out);
  if (ok) {
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
    const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    ok = dir_fd >= 0 && ::fsync(dir_fd) == 0;
    if (!ok && why != nullptr) *why = Errno("cannot fsync the folder of", *copy);
    if (dir_fd >= 0) ::close(dir_fd);
  }
  if (!ok) {
    ::unlink(copy->c_str());
    copy->clear();
  }
  return ok;
}

}  // namespace

uint32_t Crc32c(const void* data, size_t size, uint32_t crc) {
  const std::array<uint32_t, 256>& table = CrcTable();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xffu] ^ (crc >> 8);
  return ~crc;
}

RecordWriter::~RecordWriter() { Close(); }

bool RecordWriter::Open(const std::filesystem::path& path, FsyncPolicy policy, std::string* why,
                        RecordLogResume* resume) {
  Close();
  policy_ = policy;
  RecordLogResume found;
  uint64_t valid_end = 0;
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) > 0) {
    RecordReader reader;
    if (!reader.Open(path, why)) return false;
    std::string payload;
    while (reader.Next(&payload)) {
    }
    found.stats = reader.stats();
    if (found.stats.read_error) {
      if (why != nullptr) *why = path.string() + ": read error while scanning the session log";
      return false;
    }
    valid_end = std::filesystem::file_size(path, ec) - found.stats.torn_tail_bytes;
  }
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    if (why != nullptr) *why = Errno("cannot open session log", path);
    return false;
  }
  const uint64_t torn = found.stats.torn_tail_bytes;
  if (valid_end == 0) {
    if (::ftruncate(fd_, 0) != 0 || !WriteAll(fd_, kRecordLogMagic, kHeaderBytes)) {
      if (why != nullptr) *why = Errno("cannot write session log header", path);
      Close();
      return false;
    }
  } else if (torn > 0) {
    // The bytes cut off are kept unless they are just the torn record of a writer killed mid-write.
    if ((torn > kTornTailDropLimit || !IsOneTornRecord(fd_, valid_end, torn)) &&
        !SetAside(fd_, path, valid_end, torn, &found.set_aside, why)) {
      Close();
      return false;
    }
    if (::ftruncate(fd_, static_cast<off_t>(valid_end)) != 0) {
      if (why != nullptr) *why = Errno("cannot truncate the torn tail of", path);
      Close();
      return false;
    }
    found.torn_bytes_dropped = torn;
  }
  if (::lseek(fd_, 0, SEEK_END) < 0) {
    if (why != nullptr) *why = Errno("cannot seek in", path);
    Close();
    return false;
  }
  if (resume != nullptr) *resume = found;
  last_sync_ns_ = MonotonicNs();
  return true;
}

bool RecordWriter::Stage(const void* data, size_t size, std::string* why) {
  if (fd_ < 0) {
    if (why != nullptr) *why = "session log is not open";
    return false;
  }
  if (size > kMaxRecordBytes) {
    if (why != nullptr) *why = "record of " + std::to_string(size) + " bytes exceeds the session log limit";
    return false;
  }
  const size_t at = buffer_.size();
  buffer_.resize(at + 8 + size);
  PutU32(static_cast<uint32_t>(size), buffer_.data() + at);
  PutU32(Crc32c(data, size), buffer_.data() + at + 4);
  std::memcpy(buffer_.data() + at + 8, data, size);
  ++staged_records_;
  return true;
}

bool RecordWriter::Flush(std::string* why) {
  if (staged_records_ == 0) return true;
  const bool written = WriteAll(fd_, buffer_.data(), buffer_.size());
  buffer_.clear();
  const uint32_t n = staged_records_;
  staged_records_ = 0;
  if (!written) {
    if (why != nullptr) *why = std::string("session log write failed: ") + std::strerror(errno);
    return false;
  }
  records_written_ += n;
  unsynced_records_ += n;
  const bool by_count = policy_.every_records > 0 && unsynced_records_ >= policy_.every_records;
  const bool by_time =
      policy_.every_ms > 0 && MonotonicNs() - last_sync_ns_ >= int64_t{policy_.every_ms} * 1000000;
  if (by_count || by_time) return Sync(why);
  return true;
}

bool RecordWriter::Append(const void* data, size_t size, std::string* why) {
  return Stage(data, size, why) && Flush(why);
}

bool RecordWriter::Sync(std::string* why) {
  if (fd_ < 0) return true;
  if (::fdatasync(fd_) != 0) {
    if (why != nullptr) *why = std::string("session log fsync failed: ") + std::strerror(errno);
    return false;
  }
  unsynced_records_ = 0;
  last_sync_ns_ = MonotonicNs();
  return true;
}

void RecordWriter::Close() {
  if (fd_ >= 0) {
    std::string ignored;
    (void)Flush(&ignored);  // staged records are not dropped by a close
    ::fdatasync(fd_);
    ::close(fd_);
    fd_ = -1;
  }
}

RecordReader::~RecordReader() {
  if (file_ != nullptr) std::fclose(file_);
}

bool RecordReader::Open(const std::filesystem::path& path, std::string* why) {
  if (file_ != nullptr) std::fclose(file_);
  stats_ = {};
  resynced_ = false;
  checkpoints_.clear();
  scan_.clear();
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) {
    if (why != nullptr) *why = Errno("cannot open session log", path);
    return false;
  }
  std::error_code ec;
  file_size_ = std::filesystem::file_size(path, ec);
  char magic[kHeaderBytes];
  if (file_size_ < kHeaderBytes || std::fread(magic, 1, kHeaderBytes, file_) != kHeaderBytes ||
      std::memcmp(magic, kRecordLogMagic, kHeaderBytes) != 0) {
    stats_.bad_magic = true;
    if (why != nullptr) *why = path.string() + ": not a lightcap session log (bad magic)";
    std::fclose(file_);
    file_ = nullptr;
    return false;
  }
  offset_ = kHeaderBytes;
  return true;
}

bool RecordReader::Next(std::string* payload) {
  // The clean path: one header, one payload, one CRC per record, read through stdio's buffer.
  while (file_ != nullptr && offset_ < file_size_) {
    const uint64_t left = file_size_ - offset_;
    unsigned char header[kHeaderBytes];
    if (left >= kHeaderBytes && std::fread(header, 1, kHeaderBytes, file_) == kHeaderBytes) {
      const uint32_t length = GetU32(header);
      if (length <= kMaxRecordBytes && length <= left - kHeaderBytes) {
        payload->resize(length);
        if ((length == 0 || std::fread(payload->data(), 1, length, file_) == length) &&
            Crc32c(payload->data(), length) == GetU32(header + 4)) {
          offset_ += kHeaderBytes + length;
          ++stats_.records;
          return true;
        }
      }
    }
    Resync();  // offset_ is not a valid record
  }
  return false;
}

bool RecordReader::ReadAt(uint64_t at, void* out, size_t size) {
  if (at >= scan_at_ && at - scan_at_ + size <= scan_.size()) {
    std::memcpy(out, scan_.data() + (at - scan_at_), size);
    return true;
  }
  return PreadAll(fileno(file_), at, out, size);
}

uint32_t RecordReader::PrefixCrc(uint64_t end) {
  const uint64_t index = (end - crc_base_) / kCrcCheckpointBytes;
  std::vector<unsigned char> chunk;
  while (first_checkpoint_ + checkpoints_.size() <= index) {  // extend the checkpoints forward (once per byte)
    const uint64_t from = crc_base_ + (first_checkpoint_ + checkpoints_.size() - 1) * kCrcCheckpointBytes;
    const uint64_t steps = std::min<uint64_t>(index + 1 - first_checkpoint_ - checkpoints_.size(),
                                              kScanChunkBytes / kCrcCheckpointBytes);
    chunk.resize(steps * kCrcCheckpointBytes);
    if (!ReadAt(from, chunk.data(), chunk.size())) {
      stats_.read_error = true;
      return 0;
    }
    for (uint64_t k = 0; k < steps; ++k)
      checkpoints_.push_back(Crc32c(chunk.data() + k * kCrcCheckpointBytes, kCrcCheckpointBytes, checkpoints_.back()));
  }
  const uint64_t from = crc_base_ + index * kCrcCheckpointBytes;
  unsigned char rest[kCrcCheckpointBytes];
  if (!ReadAt(from, rest, end - from)) {
    stats_.read_error = true;
    return 0;
  }
  return Crc32c(rest, end - from, checkpoints_[index - first_checkpoint_]);
}

// Resynchronisation, from a header at offset_ that is not a valid record.
//
// Rule: the next record is at the first offset p > offset_ whose header has a length of 1..kMaxRecordBytes that
// fits in the file and whose payload's CRC32C equals the header's. Length 0 is refused here (a CRC of 0 then
// matches, so every 8 zero bytes — a zeroed block is the commonest damage — would pass); an empty record just
// after damage is therefore counted as damage. Starting at offset_ + 1 rather than trusting a length whose CRC
// failed also recovers from a damaged length that still looked plausible (it would skip valid records).
//
// False positives: at an offset that is not a record, the CRC of the bytes after a plausible length equals four
// unrelated header bytes with probability 2^-32. In random bytes the length test passes at only 1/64 of the
// offsets (2^26 of 2^32 values; fewer when the file is shorter), so a scan over D damaged bytes returns a phantom
// record with probability below D·2^-38 (a damaged megabyte: 4e-6); in structured bytes (shifted record data,
// small numbers) nearly every offset may pass the length test: below D·2^-32 (a damaged megabyte: 2.4e-4).
// A phantom is CRC-valid, so it is returned (the session reader most likely counts it undecodable) and reading
// goes on after it; only if its length spanned valid records would those be hidden. Payloads that themselves
// contain framed records could match too; lightcap's do not.
//
// Work: every offset is a candidate once, so O(N) candidates for N bytes. Computing each candidate's CRC from its
// payload would cost up to kMaxRecordBytes per candidate: O(N · kMaxRecordBytes) for garbage whose lengths all
// look plausible (and ~0.3 MB of CRC per damaged byte even for random garbage in a 50 MB log). Instead the CRC of
// [a, b) comes from prefix CRCs by CRC32C's linearity: crc(a..b) = P(b) ^ x^(8(b-a))·P(a) mod the polynomial
// (zlib's crc32_combine), with P(a) advanced one byte per candidate and P(b) = a checkpoint every 256 bytes plus
// < 256 bytes. Each byte enters the checkpoints once per file; only those not yet behind the scan are kept
// (<= kMaxRecordBytes/256 · 4 = 1 MiB). A candidate that passes the length test costs < 256 bytes of CRC and four
// 32-step GF(2) multiplications: O(N) in all, and no cap on the work is needed — a cap would have to give up and
// call valid records after the damage a torn tail, which the writer would cut.
void RecordReader::Resync() {
  const uint64_t damaged_at = offset_;
  const auto give_up = [&](bool read_error) {
    if (read_error) {
      stats_.read_error = true;
    } else {
      stats_.torn_tail_bytes = file_size_ - damaged_at;
    }
    offset_ = file_size_;
  };
  if (file_size_ - damaged_at < 1 + kHeaderBytes + 1) return give_up(false);  // no room for a record after it
  // Prefix CRCs from the first damaged header; a later resync past the checkpoints' end starts them again there.
  const uint64_t first_a = damaged_at + 1 + kHeaderBytes;
  if (!resynced_ || crc_base_ + (first_checkpoint_ + checkpoints_.size() - 1) * kCrcCheckpointBytes < damaged_at) {
    resynced_ = true;
    crc_base_ = damaged_at;
    first_checkpoint_ = 0;
    checkpoints_.assign(1, 0u);  // Crc32c of nothing
  }
  uint32_t crc_a = PrefixCrc(first_a);  // P(a) for a = p + 8, the payload start of candidate p
  if (stats_.read_error) return give_up(true);
  for (uint64_t p = damaged_at + 1; p + kHeaderBytes + 1 <= file_size_; ++p) {
    if (p < scan_at_ || p + kHeaderBytes + 1 > scan_at_ + scan_.size()) {
      scan_at_ = p;
      scan_.resize(static_cast<size_t>(std::min<uint64_t>(kScanChunkBytes, file_size_ - p)));
      if (!PreadAll(fileno(file_), p, scan_.data(), scan_.size())) {
        scan_.clear();
        return give_up(true);
      }
      // Checkpoints wholly behind the scan are never needed again.
      const uint64_t keep_from = (p + kHeaderBytes - crc_base_) / kCrcCheckpointBytes;
      while (checkpoints_.size() > 1 && first_checkpoint_ < keep_from) {
        checkpoints_.pop_front();
        ++first_checkpoint_;
      }
    }
    const auto* h = reinterpret_cast<const unsigned char*>(scan_.data()) + (p - scan_at_);
    const uint32_t length = GetU32(h);
    if (length != 0 && length <= kMaxRecordBytes && length <= file_size_ - p - kHeaderBytes) {
      const uint32_t crc = PrefixCrc(p + kHeaderBytes + length) ^ ShiftCrc(crc_a, length);
      if (stats_.read_error) return give_up(true);
      if (crc == GetU32(h + 4)) {
        ++stats_.corrupt_records;
        stats_.damaged_bytes += p - damaged_at;
        offset_ = p;
        if (fseeko(file_, static_cast<off_t>(p), SEEK_SET) != 0) give_up(true);
        return;
      }
    }
    crc_a = CrcAddByte(crc_a, h[kHeaderBytes]);
  }
  give_up(false);
}

std::string RecordReader::Summary() const {
  std::string damaged;
  if (stats_.damaged_bytes > 0) damaged = " (" + std::to_string(stats_.damaged_bytes) + " bytes skipped)";
  return std::to_string(stats_.records) + " records, " + std::to_string(stats_.corrupt_records) + " corrupt" +
         damaged + ", torn tail " + std::to_string(stats_.torn_tail_bytes) + " bytes" +
         (stats_.read_error ? ", stopped by a read error" : "");
}

}  // namespace lightcap::wire
