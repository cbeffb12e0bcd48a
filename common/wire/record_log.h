// Session log: an append-only file of length-delimited records with a CRC32C each, crash-safe to read back.
//
// File layout (little-endian):
//   magic   8 bytes  "LCLOG1\n\0"
//   record  u32 payload_length | u32 crc32c(payload) | payload bytes        (repeated)
// A payload is one serialized lightcap.v1 message (a session-log record); the log itself does not care which.
//
// Reading. A record is valid when its length is at most kMaxRecordBytes, it fits in the file, and its payload's
// CRC32C matches. Where the next header is not a valid record (a length that cannot be one, a record running past
// the end of the file, or a CRC that fails) the reader *resynchronises*: it scans forward byte by byte for the
// next offset that holds a valid record of at least one payload byte, counts the skipped bytes as damaged
// (RecordLogStats::damaged_bytes, one corrupt_records per damaged region) and goes on from there, so one damaged
// length field or payload costs that record only. A false match in damaged bytes (a plausible length and a
// matching CRC) has a probability of ~2^-32 per damaged byte (2^-38 in random bytes); the scan is O(file size)
// (record_log.cc, Resync). Bytes with no valid record after them are the *torn tail*. Damage is never returned.
//
// Crash safety: a record is complete once its last payload byte is on disk. A writer killed mid-record leaves a
// torn tail (a partial header or payload at the end); RecordWriter::Open() cuts the torn tail before appending,
// so a restarted recorder resumes the same log. A tail that is not just one record cut short (or is larger than
// kTornTailDropLimit) is first copied to `<log>.damaged-<unix_ns>` next to the log and fsynced, so truncating
// never destroys bytes that could matter. Damage in the middle stays where it is: every reader skips and reports
// it again, and appending after it is safe.
#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <string>

namespace lightcap::wire {

// CRC-32C (Castagnoli), as used by iSCSI/ext4/LevelDB; crc32c("123456789") = 0xE3069283.
uint32_t Crc32c(const void* data, size_t size, uint32_t crc = 0);

inline constexpr char kRecordLogMagic[8] = {'L', 'C', 'L', 'O', 'G', '1', '\n', '\0'};
// Largest record accepted when reading (bytes); a longer length field is treated as corruption.
inline constexpr uint32_t kMaxRecordBytes = 64u << 20;
// RecordWriter::Open drops a torn tail without keeping a copy only when it is what a writer killed mid-write
// leaves — the start of one record (fewer than 8 bytes, or a header whose length runs past the end of the file)
// — and at most this long. A kill -9 during a batch's write(2) tears only the record being written when the
// kernel stopped; the host's records are a few hundred bytes to ~1 KB (the demo's largest: 1090 bytes), so 64 KiB
// is far above any torn record yet small next to a session. Anything else cut off the end (garbage after the
// last record, a cut record larger than this, complete records whose CRC fails at the end) is copied aside first.
inline constexpr uint64_t kTornTailDropLimit = 64u << 10;

struct RecordLogStats {
  uint64_t records = 0;           // complete, checksum-valid records returned
  uint64_t corrupt_records = 0;   // damaged regions skipped by a resync (a record whose CRC failed, a header
                                  // that cannot be a record, ...) with a valid record after each
  uint64_t damaged_bytes = 0;     // bytes of those regions (skipped; they stay in the file)
  uint64_t torn_tail_bytes = 0;   // bytes from the first damaged header with no valid record after it to the end
  bool bad_magic = false;         // the file is not a lightcap log
  bool read_error = false;        // an I/O error stopped the reader early (what follows is unread, not torn)
};

// What RecordWriter::Open found in an existing log and did about it.
struct RecordLogResume {
  RecordLogStats stats;                 // the log as read before appending (records found, damage, torn tail)
  uint64_t torn_bytes_dropped = 0;      // cut off the end (= stats.torn_tail_bytes)
  std::filesystem::path set_aside;      // where those bytes were copied (fsynced) before the cut; empty = not
                                        // copied (nothing cut, or a single torn record <= kTornTailDropLimit)
};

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

  // Opens (creating if needed) the log at path for appending. An existing log is read first: a torn tail is
  // truncated and appending resumes after the last valid record; before the cut, a tail that is more than one
  // torn record (see kTornTailDropLimit) is copied to `<path>.damaged-<unix_ns>` and fsynced. *resume says what
  // was found and done. False with *why set (and nothing truncated) when the file cannot be opened or read, is
  // not a lightcap log, or the tail cannot be copied aside.
  [[nodiscard]] bool Open(const std::filesystem::path& path, FsyncPolicy policy, std::string* why,
                          RecordLogResume* resume = nullptr);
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

class RecordReader {
 public:
  RecordReader() = default;
  ~RecordReader();
  RecordReader(const RecordReader&) = delete;
  RecordReader& operator=(const RecordReader&) = delete;

  [[nodiscard]] bool Open(const std::filesystem::path& path, std::string* why);
  // Next valid record into *payload, resynchronising past damage; false at the end (clean end or torn tail).
  [[nodiscard]] bool Next(std::string* payload);
  const RecordLogStats& stats() const { return stats_; }
  // "1200 records, 0 corrupt, torn tail 13 bytes"; with damage "1199 records, 1 corrupt (412 bytes skipped), ...".
  std::string Summary() const;

 private:
  // From a damaged header at offset_: offset_ = the next valid record (counted as damage) or the end of the file
  // (the rest is the torn tail).
  void Resync();
  bool ReadAt(uint64_t at, void* out, size_t size);
  uint32_t PrefixCrc(uint64_t end);  // Crc32c of the file's bytes [crc_base_, end)

  std::FILE* file_ = nullptr;
  uint64_t file_size_ = 0;
  uint64_t offset_ = 0;
  RecordLogStats stats_;
  // Resync state (unused on a clean file): prefix CRCs every kCrcCheckpointBytes from crc_base_ (the first
  // damaged header), only the window still needed, so a candidate's CRC costs O(kCrcCheckpointBytes) not O(length).
  bool resynced_ = false;
  uint64_t crc_base_ = 0;
  uint64_t first_checkpoint_ = 0;       // index of checkpoints_.front()
  std::deque<uint32_t> checkpoints_;    // checkpoints_[k] = PrefixCrc(crc_base_ + (first_checkpoint_ + k) * step)
  std::string scan_;                    // the bytes [scan_at_, scan_at_ + scan_.size()) of the file
  uint64_t scan_at_ = 0;
};

}  // namespace lightcap::wire
