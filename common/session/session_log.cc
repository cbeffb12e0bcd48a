// Session log writer and reader over the record log, in the session folder's file order.
#include "common/session/session_log.h"

#include <algorithm>
#include <system_error>

#include "common/base/error.h"

namespace lightcap::session {

std::vector<std::filesystem::path> SessionLogFiles(const SessionPaths& paths) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  if (!std::filesystem::is_directory(paths.LogDir(), ec)) return files;
  for (const std::filesystem::directory_entry& entry : std::filesystem::directory_iterator(paths.LogDir(), ec)) {
    if (entry.is_regular_file(ec) && entry.path().extension() == ".lclog") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end(),
            [](const std::filesystem::path& a, const std::filesystem::path& b) { return a.filename() < b.filename(); });
  return files;
}

SessionLogWriter::SessionLogWriter(const std::filesystem::path& path, wire::FsyncPolicy policy) : path_(path) {
  std::string why;  // names the path already
  if (!writer_.Open(path, policy, &why, &resume_)) throw InputError(why);
}

void SessionLogWriter::Append(const v1::SessionRecord& record) {
  buffer_.clear();
  std::string why;
  if (!record.SerializeToString(&buffer_)) throw InputError(path_.string() + ": cannot serialize a session record");
  if (!writer_.Append(buffer_, &why)) throw InputError(path_.string() + ": " + why);
}

void SessionLogWriter::AppendSerialized(const std::string& record_bytes) {
  std::string why;
  if (!writer_.Append(record_bytes, &why)) throw InputError(path_.string() + ": " + why);
}

void SessionLogWriter::StageSerialized(const std::string& record_bytes) {
  std::string why;
  if (!writer_.Stage(record_bytes.data(), record_bytes.size(), &why)) throw InputError(path_.string() + ": " + why);
}

void SessionLogWriter::Flush() {
  std::string why;
  if (!writer_.Flush(&why)) throw InputError(path_.string() + ": " + why);
}

void SessionLogWriter::Sync() {
  std::string why;
  if (!writer_.Sync(&why)) throw InputError(path_.string() + ": " + why);
}

void SessionLogWriter::Close() {
  std::string why;
  if (writer_.is_open() && !writer_.Sync(&why)) throw InputError(path_.string() + ": " + why);
  writer_.Close();
}

SessionLogReader::SessionLogReader(const SessionPaths& paths) : files_(SessionLogFiles(paths)) {}

SessionLogReader::SessionLogReader(std::vector<std::filesystem::path> files) : files_(std::move(files)) {}

void SessionLogReader::AddStats() {
  if (reader_.stats().read_error) throw InputError(files_[next_file_ - 1].string() + ": read error");
  corrupt_records_ += reader_.stats().corrupt_records;
  damaged_bytes_ += reader_.stats().damaged_bytes;
  torn_tail_bytes_ += reader_.stats().torn_tail_bytes;
}

bool SessionLogReader::OpenNextFile() {
  if (next_file_ >= files_.size()) return false;
  const std::filesystem::path& path = files_[next_file_++];
  std::string why;  // Open() closes the previous file and names the path in why
  if (!reader_.Open(path, &why)) throw InputError(why);
  open_ = true;
  return true;
}

bool SessionLogReader::Next(v1::SessionRecord* record) {
  while (true) {
    if (!open_ && !OpenNextFile()) return false;
    if (reader_.Next(&payload_)) {
      if (record->ParseFromString(payload_)) {
        ++records_;
        return true;
      }
      ++undecodable_;
      continue;
    }
    AddStats();
    open_ = false;
  }
}

std::string SessionLogReader::Summary() const {
  return std::to_string(files_.size()) + (files_.size() == 1 ? " file, " : " files, ") + std::to_string(records_) +
         " records, " + std::to_string(undecodable_) + " undecodable, " + std::to_string(corrupt_records_) +
         " corrupt" + (damaged_bytes_ > 0 ? " (" + std::to_string(damaged_bytes_) + " bytes skipped)" : "") +
         ", torn tail " + std::to_string(torn_tail_bytes_) + " bytes";
}

}  // namespace lightcap::session
