// Session log: an append-only file of length-delimited records with a CRC32C each, crash-safe to read back.
//
// File layout (little-endian):
//   magic   8 bytes  "LCLOG1\n\0"
//   record  u32 payload_length | u32 crc32c(payload) | payload bytes        (repeated)
// A payload is one serialized lightcap.v1 message (a session-log record); the log itself does not care which.
//
// Crash safety: a record is complete once its last payload byte is on disk. A writer killed mid-record leaves a
// *torn tail* (a partial header or payload at the end of the file); the reader stops cleanly before it and says
// how many bytes it ignored, and RecordWriter::Open() on that file truncates the torn tail before appending, so a
// restarted recorder resumes the same log. A record whose CRC fails in the middle of a file is counted, skipped
// (its length is known) and reported — never returned as data.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace lightcap::wire {

// CRC-32C (Castagnoli), as used by iSCSI/ext4/LevelDB; crc32c("123456789") = 0xE3069283.
uint32_t Crc32c(const void* data, size_t size, uint32_t crc = 0);

inline constexpr char kRecordLogMagic[8] = {'L', 'C', 'L', 'O', 'G', '1', '\n', '\0'};
// Largest record accepted when reading (bytes); a longer length field is treated as corruption.
inline constexpr uint32_t kMaxRecordBytes = 64u << 20;

// When the writer calls fsync(2). Appends always reach the kernel (write(2)) before Append() returns, so a
// crash of the *process* (kill -9) never loses a complete record; fsync bounds what a crash of the *machine*
// may lose.
struct FsyncPolicy {
  uint32_t every_records = 256;   // fsync after this many records since the last (0 = never by count)
  uint32_t every_ms = 200;        // ... or when this much time has passed since the last (0 = never by time)
};

class RecordWriter {
 public:
  RecordWriter() = default;
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  // Opens (creating if needed) the log at path for appending. An existing log is scanned: a torn tail is
  // truncated (*torn_bytes_dropped says how much) and appending resumes after the last complete record.
  // False with *why set when the file cannot be opened or is not a lightcap log.
  [[nodiscard]] bool Open(const std::filesystem::path& path, FsyncPolicy policy, std::string* why,
                          uint64_t* records_found = nullptr, uint64_t* torn_bytes_dropped = nullptr);
  // Frames one record into the pending batch (no I/O); Flush() writes the batch with one write(2). A record is
  // complete on disk — kill -9 safe — once the Flush() that wrote it returned.
  [[nodiscard]] bool Stage(const void* data, size_t size, std::string* why);
  [[nodiscard]] bool Flush(std::string* why);
  // Appends one record (Stage + Flush: one write(2) of header+payload). False with *why on an I/O error.
  [[nodiscard]] bool Append(const void* data, size_t size, std::string* why);
  [[nodiscard]] bool Append(const std::string& payload, std::string* why) {
    return Append(payload.data(), payload.size(), why);
  }
  // fsync now.
  [[nodiscard]] bool Sync(std::string* why);
  void Close();
  bool is_open() const { return fd_ >= 0; }
  uint64_t records_written() const { return records_written_; }

 private:
  int fd_ = -1;
  FsyncPolicy policy_;
  uint64_t records_written_ = 0;
  uint32_t unsynced_records_ = 0;
  uint32_t staged_records_ = 0;
  int64_t last_sync_ns_ = 0;
  std::string buffer_;
};

struct RecordLogStats {
  uint64_t records = 0;           // complete, checksum-valid records returned
  uint64_t corrupt_records = 0;   // complete records whose CRC failed (skipped)
  uint64_t torn_tail_bytes = 0;   // bytes of an incomplete last record (ignored)
  bool bad_magic = false;         // the file is not a lightcap log
};

class RecordReader {
 public:
  RecordReader() = default;
  ~RecordReader();
  RecordReader(const RecordReader&) = delete;
  RecordReader& operator=(const RecordReader&) = delete;

  [[nodiscard]] bool Open(const std::filesystem::path& path, std::string* why);
  // Next valid record into *payload; false at the end (clean end, torn tail, or unreadable length).
  [[nodiscard]] bool Next(std::string* payload);
  const RecordLogStats& stats() const { return stats_; }
  // "1200 records, 0 corrupt, torn tail 13 bytes".
  std::string Summary() const;

 private:
  std::FILE* file_ = nullptr;
  uint64_t file_size_ = 0;
  uint64_t offset_ = 0;
  RecordLogStats stats_;
};

}  // namespace lightcap::wire
