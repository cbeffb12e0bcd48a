// The session log of a session folder: SessionRecords in log/*.lclog (docs/formats.md "The session log").
//
//   SessionLogReader reader(SessionPaths(dir));
//   v1::SessionRecord record;
//   while (reader.Next(&record)) { ... }
//   reader.Summary();  // "2 files, 4012 records, 0 undecodable, 0 corrupt, torn tail 0 bytes"
// Framing, CRC, resynchronisation past damage and crash safety are those of common/wire/record_log.h; this layer
// adds the record type and the folder's file order. Host style: problems opening, reading or writing a file throw
// InputError; a damaged record is counted and skipped, never returned.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/session/session_folder.h"
#include "common/wire/record_log.h"
#include "proto/lightcap/v1/session.pb.h"

namespace lightcap::session {

// Every log/*.lclog of the session, in file-name order (the order to read them in). Empty when log/ is missing.
std::vector<std::filesystem::path> SessionLogFiles(const SessionPaths& paths);

// Appends SessionRecords to one log file.
class SessionLogWriter {
 public:
  // Opens (creating or resuming) `path`; InputError naming the file when it cannot. resume() says what an
  // existing log held and whether a damaged tail was cut (and copied aside).
  explicit SessionLogWriter(const std::filesystem::path& path, wire::FsyncPolicy policy = {});
  // Serializes and appends one record; InputError on an I/O error.
  void Append(const v1::SessionRecord& record);
  // Appends one already serialized SessionRecord (the live host frames a received Envelope's bytes without
  // parsing them again); InputError on an I/O error.
  void AppendSerialized(const std::string& record_bytes);
  // Batching for the live host: Stage() frames a serialized record (no I/O), Flush() writes every staged record
  // with one write(2). InputError on an I/O error.
  void StageSerialized(const std::string& record_bytes);
  void Flush();
  // fsync now; InputError on failure.
  void Sync();
  // fsyncs and closes; InputError on failure. The destructor closes without checking.
  void Close();
  uint64_t records_written() const { return writer_.records_written(); }
  const wire::RecordLogResume& resume() const { return resume_; }

 private:
  std::filesystem::path path_;
  wire::RecordWriter writer_;
  wire::RecordLogResume resume_;
  std::string buffer_;
};

// Reads every record of every log file of a session, in order.
class SessionLogReader {
 public:
  // InputError when a log file cannot be opened or is not a lightcap log. No log files: reads nothing.
  explicit SessionLogReader(const SessionPaths& paths);
  // Reads one file only.
  explicit SessionLogReader(std::vector<std::filesystem::path> files);

  // Next record that parses as a SessionRecord, into *record; false at the end of the last file.
  [[nodiscard]] bool Next(v1::SessionRecord* record);

  const std::vector<std::filesystem::path>& files() const { return files_; }
  uint64_t records() const { return records_; }
  // Records whose CRC was fine but which did not parse as a SessionRecord (skipped).
  uint64_t undecodable() const { return undecodable_; }
  // Damaged regions skipped (and their bytes) and torn tails, summed over the files read so far.
  uint64_t corrupt_records() const { return corrupt_records_; }
  uint64_t damaged_bytes() const { return damaged_bytes_; }
  uint64_t torn_tail_bytes() const { return torn_tail_bytes_; }
  std::string Summary() const;

 private:
  bool OpenNextFile();
  void AddStats();

  std::vector<std::filesystem::path> files_;
  std::size_t next_file_ = 0;
  wire::RecordReader reader_;
  bool open_ = false;
  std::string payload_;
  uint64_t records_ = 0;
  uint64_t undecodable_ = 0;
  uint64_t corrupt_records_ = 0;
  uint64_t damaged_bytes_ = 0;
  uint64_t torn_tail_bytes_ = 0;
};

}  // namespace lightcap::session
