// Session log writer and reader with CRC32C per record and torn-tail recovery.
#include "common/wire/record_log.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>

namespace lightcap::wire {
namespace {

constexpr size_t kHeaderBytes = 8;

std::array<uint32_t, 256> MakeCrcTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
    table[i] = c;
  }
  return table;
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

}  // namespace

uint32_t Crc32c(const void* data, size_t size, uint32_t crc) {
  static const std::array<uint32_t, 256> table = MakeCrcTable();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xffu] ^ (crc >> 8);
  return ~crc;
}

RecordWriter::~RecordWriter() { Close(); }

bool RecordWriter::Open(const std::filesystem::path& path, FsyncPolicy policy, std::string* why,
                        uint64_t* records_found, uint64_t* torn_bytes_dropped) {
  Close();
  policy_ = policy;
  uint64_t valid_end = 0;
  uint64_t found = 0;
  uint64_t torn = 0;
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) > 0) {
    RecordReader reader;
    if (!reader.Open(path, why)) return false;
    std::string payload;
    valid_end = kHeaderBytes;
    while (reader.Next(&payload)) {
    }
    found = reader.stats().records;
    torn = reader.stats().torn_tail_bytes;
    valid_end = std::filesystem::file_size(path, ec) - torn;
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    if (why != nullptr) *why = Errno("cannot open session log", path);
    return false;
  }
  if (valid_end == 0) {
    if (::ftruncate(fd_, 0) != 0 || !WriteAll(fd_, kRecordLogMagic, kHeaderBytes)) {
      if (why != nullptr) *why = Errno("cannot write session log header", path);
      Close();
      return false;
    }
  } else if (torn > 0 && ::ftruncate(fd_, static_cast<off_t>(valid_end)) != 0) {
    if (why != nullptr) *why = Errno("cannot truncate the torn tail of", path);
    Close();
    return false;
  }
  if (::lseek(fd_, 0, SEEK_END) < 0) {
    if (why != nullptr) *why = Errno("cannot seek in", path);
    Close();
    return false;
  }
  if (records_found != nullptr) *records_found = found;
  if (torn_bytes_dropped != nullptr) *torn_bytes_dropped = torn;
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
  while (file_ != nullptr) {
    if (offset_ == file_size_) return false;
    unsigned char header[8];
    if (file_size_ - offset_ < 8 || std::fread(header, 1, 8, file_) != 8) {
      stats_.torn_tail_bytes = file_size_ - offset_;
      offset_ = file_size_;
      return false;
    }
    const uint32_t length = GetU32(header);
    const uint32_t crc = GetU32(header + 4);
    if (length > kMaxRecordBytes || file_size_ - offset_ - 8 < length) {
      // Either the last record was cut short, or the length itself is damaged: nothing after it is trustworthy.
      stats_.torn_tail_bytes = file_size_ - offset_;
      offset_ = file_size_;
      return false;
    }
    payload->resize(length);
    if (length > 0 && std::fread(payload->data(), 1, length, file_) != length) {
      stats_.torn_tail_bytes = file_size_ - offset_;
      offset_ = file_size_;
      return false;
    }
    offset_ += 8 + length;
    if (Crc32c(payload->data(), payload->size()) != crc) {
      ++stats_.corrupt_records;
      continue;
    }
    ++stats_.records;
    return true;
  }
  return false;
}

std::string RecordReader::Summary() const {
  return std::to_string(stats_.records) + " records, " + std::to_string(stats_.corrupt_records) +
         " corrupt, torn tail " + std::to_string(stats_.torn_tail_bytes) + " bytes";
}

}  // namespace lightcap::wire
