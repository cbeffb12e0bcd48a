// libFuzzer target: the session-log reader (wire::RecordReader, session::SessionLogReader) and the writer's resume
// (RecordWriter::Open) on log files made from the input (tests/fuzz/record_log_input.h; docs/wire.md "Fuzzing").
//
// Oracle: the independent, naive walk of the documented framing and resync rule (tests/fuzz/record_log_walk.h)
// gives the records, the damaged regions and their bytes, and the torn tail. The readers must return exactly those
// records in order (so every record returned passes its CRC), and their counters must add up to the file: magic +
// every record + damaged bytes + torn tail = file size. Resuming the file for appending must cut exactly the torn
// tail (after copying it aside byte for byte unless it is one torn record of <= kTornTailDropLimit), leave
// everything before it byte for byte, and the appended record must read back last. No crash, leak or UB.
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/session/session_log.h"
#include "common/wire/record_log.h"
#include "proto/lightcap/v1/session.pb.h"
#include "tests/fuzz/fuzz_check.h"
#include "tests/fuzz/record_log_input.h"
#include "tests/fuzz/record_log_walk.h"

namespace {

namespace fs = std::filesystem;
namespace wire = lightcap::wire;
using lightcap::fuzz::GetU32;

using Expected = lightcap::fuzz::LogWalk;
using lightcap::fuzz::Walk;

// Whether RecordWriter::Open must copy the torn tail aside before cutting it: unless it is the start of one
// record (< 8 bytes, or a header whose length runs past the end) of at most kTornTailDropLimit bytes.
bool KeptAside(const std::string& file, uint64_t torn) {
  if (torn == 0) return false;
  if (torn > wire::kTornTailDropLimit) return true;
  if (torn < 8) return false;
  const uint32_t length = GetU32(file, file.size() - torn);
  return !(length <= wire::kMaxRecordBytes && 8 + uint64_t{length} > torn);
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

fs::path g_dir;

void WriteFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  FUZZ_CHECK(out.good(), "cannot write the fuzz file");
}

void CheckRecordReader(const fs::path& path, const std::string& file, const Expected& want) {
  wire::RecordReader reader;
  std::string why;
  const bool opened = reader.Open(path, &why);
  FUZZ_CHECK(opened == !want.bad_magic, "opens exactly the files with the magic");
  FUZZ_CHECK(reader.stats().bad_magic == want.bad_magic, "bad_magic flag");
  if (!opened) {
    FUZZ_CHECK(!why.empty() && why.find('\n') == std::string::npos, "a one-line reason for a bad file");
    std::string payload;
    FUZZ_CHECK(!reader.Next(&payload), "a reader that did not open returns nothing");
    return;
  }
  std::string payload;
  size_t n = 0;
  uint64_t record_bytes = 0;
  while (reader.Next(&payload)) {
    FUZZ_CHECK(n < want.records.size(), "more records than the file holds");
    FUZZ_CHECK(payload == want.records[n], "a record that is not the file's next CRC-valid record");
    record_bytes += 8 + payload.size();
    ++n;
  }
  FUZZ_CHECK(!reader.Next(&payload), "Next after the end stays at the end");
  const wire::RecordLogStats& s = reader.stats();
  FUZZ_CHECK(n == want.records.size() && s.records == n, "records returned = records counted = CRC-valid records");
  FUZZ_CHECK(s.corrupt_records == want.corrupt, "damaged regions counted");
  FUZZ_CHECK(s.damaged_bytes == want.damaged, "damaged bytes counted");
  FUZZ_CHECK(s.torn_tail_bytes == want.torn, "torn tail bytes");
  FUZZ_CHECK(!s.read_error, "no read error");
  FUZZ_CHECK(8 + record_bytes + s.damaged_bytes + s.torn_tail_bytes == file.size(), "the stats add up to the file");
  FUZZ_CHECK(reader.Summary().find(std::to_string(s.records) + " records") == 0, "the summary names the count");
}

// A restarted recorder: RecordWriter::Open cuts the torn tail (copied aside first when it could matter) and
// appends after the last valid record.
void CheckResume(const fs::path& path, const std::string& file, const Expected& want) {
  wire::RecordWriter writer;
  std::string why;
  wire::RecordLogResume resume;
  const bool opened = writer.Open(path, wire::FsyncPolicy{0, 0}, &why, &resume);
  if (want.bad_magic && !file.empty()) {
    FUZZ_CHECK(!opened && !why.empty(), "the writer refuses a file that is not a log");
    return;
  }
  FUZZ_CHECK(opened, why.c_str());
  FUZZ_CHECK(resume.stats.records == want.records.size(), "records found on resume");
  FUZZ_CHECK(resume.torn_bytes_dropped == want.torn, "torn bytes dropped on resume");
  FUZZ_CHECK(resume.set_aside.empty() == !KeptAside(file, want.torn),
             "the tail is copied aside exactly when it could matter");
  if (!resume.set_aside.empty()) {
    FUZZ_CHECK(ReadFile(resume.set_aside) == file.substr(file.size() - want.torn), "the copy holds the cut bytes");
    fs::remove(resume.set_aside);
  }
  const std::string tail = "appended after resume";
  FUZZ_CHECK(writer.Append(tail, &why), why.c_str());
  writer.Close();
  const std::string kept =
      file.empty() ? std::string(wire::kRecordLogMagic, 8) : file.substr(0, file.size() - want.torn);
  const std::string now = ReadFile(path);
  FUZZ_CHECK(now == kept + lightcap::fuzz::Frame(tail),
             "resume keeps every byte before the torn tail and appends after it");
  wire::RecordReader reader;
  FUZZ_CHECK(reader.Open(path, &why), why.c_str());
  std::vector<std::string> got;
  std::string payload;
  while (reader.Next(&payload)) got.push_back(payload);
  FUZZ_CHECK(got == Walk(now).records, "after resume: the records the walk finds");
  FUZZ_CHECK(reader.stats().torn_tail_bytes == 0, "no torn tail after resume");
  std::vector<std::string> expected = want.records;
  expected.push_back(tail);
  // Without damage before the cut this is certain. With damage, a resync candidate in it whose record would reach
  // into the appended bytes could (p = 2^-32; a fuzzer can solve for it) match now and hide what follows it.
  if (want.corrupt == 0) {
    FUZZ_CHECK(got == expected, "after resume: the old records, then the appended one");
    FUZZ_CHECK(reader.stats().corrupt_records == 0, "no damage after resume");
  }
}

void CheckSessionLogReader(const std::vector<fs::path>& paths, const std::vector<Expected>& want) {
  lightcap::session::SessionLogReader reader(paths);
  uint64_t valid = 0, undecodable = 0, corrupt = 0, damaged = 0, torn = 0;
  std::vector<std::string> parsed;  // the CRC-valid payloads that parse, re-serialized, in order
  size_t files_ok = 0;
  for (const Expected& e : want) {
    if (e.bad_magic) break;  // the reader throws when it reaches this file
    ++files_ok;
    for (const std::string& p : e.records) {
      lightcap::v1::SessionRecord r;
      if (r.ParseFromString(p)) {
        parsed.push_back(r.SerializeAsString());
      } else {
        ++undecodable;
      }
      ++valid;
    }
    corrupt += e.corrupt;
    damaged += e.damaged;
    torn += e.torn;
  }
  size_t n = 0;
  bool threw = false;
  try {
    lightcap::v1::SessionRecord record;
    while (reader.Next(&record)) {
      FUZZ_CHECK(n < parsed.size(), "more session records than the files hold");
      FUZZ_CHECK(record.SerializeAsString() == parsed[n], "a session record that is not the next valid one");
      ++n;
    }
  } catch (const lightcap::InputError& e) {
    threw = true;
    FUZZ_CHECK(std::string(e.what()).find("bad magic") != std::string::npos, e.what());
  }
  FUZZ_CHECK(threw == (files_ok < want.size()), "throws exactly at a file that is not a log");
  FUZZ_CHECK(n == parsed.size() && reader.records() == n, "every parsing record returned and counted");
  FUZZ_CHECK(reader.undecodable() == undecodable, "undecodable records counted");
  FUZZ_CHECK(reader.records() + reader.undecodable() == valid, "records + undecodable = CRC-valid records");
  if (!threw) {
    FUZZ_CHECK(reader.corrupt_records() == corrupt, "damaged regions summed over the files");
    FUZZ_CHECK(reader.damaged_bytes() == damaged, "damaged bytes summed over the files");
    FUZZ_CHECK(reader.torn_tail_bytes() == torn, "torn tails summed over the files");
  }
  (void)reader.Summary();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
  g_dir = base / ("lightcap-fuzz-record-log-" + std::to_string(::getpid()));
  fs::create_directories(g_dir);
  std::atexit([] {
    std::error_code ec;
    fs::remove_all(g_dir, ec);
  });
  FUZZ_CHECK(wire::Crc32c("123456789", 9) == 0xE3069283u, "CRC-32C check value");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<std::string> files = lightcap::fuzz::FilesOf(data, size);
  std::vector<fs::path> paths;
  std::vector<Expected> want;
  for (size_t i = 0; i < files.size(); ++i) {
    paths.push_back(g_dir / ("log" + std::to_string(i) + ".lclog"));
    WriteFile(paths.back(), files[i]);
    want.push_back(Walk(files[i]));
    CheckRecordReader(paths.back(), files[i], want.back());
  }
  CheckSessionLogReader(paths, want);
  for (size_t i = 0; i < files.size(); ++i) CheckResume(paths[i], files[i], want[i]);
  return 0;
}
