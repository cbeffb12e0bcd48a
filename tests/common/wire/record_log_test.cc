// Session log: CRC32C vector, round trip, torn tails at every byte, mid-file corruption, kill -9 of a writer.
#include "common/wire/record_log.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/common/wire/record_log_testing.h"
#include "tests/testing/test_support.h"

namespace lightcap::wire {
namespace {

namespace fs = std::filesystem;

std::string Payload(int i) { return "record-" + std::to_string(i) + std::string(static_cast<size_t>(i % 17), 'x'); }

using log_testing::ReadAll;

void WriteRecords(const fs::path& path, int count) {
  RecordWriter writer;
  std::string why;
  ASSERT_TRUE(writer.Open(path, {}, &why)) << why;
  for (int i = 0; i < count; ++i) ASSERT_TRUE(writer.Append(Payload(i), &why)) << why;
}

TEST(Crc32c, MatchesTheStandardCheckValue) {
  EXPECT_EQ(Crc32c("123456789", 9), 0xE3069283u);  // RFC 3720 / the CRC catalogue's check value
  EXPECT_EQ(Crc32c("", 0), 0u);
  // Incremental use gives the same result as one call.
  EXPECT_EQ(Crc32c("6789", 4, Crc32c("12345", 5)), 0xE3069283u);
}

TEST(RecordLog, RoundTripsEveryRecordInOrder) {
  const fs::path path = testing::ScratchDir() / "log.lclog";
  WriteRecords(path, 500);
  RecordLogStats stats;
  const std::vector<std::string> records = ReadAll(path, &stats);
  ASSERT_EQ(records.size(), 500u);
  for (int i = 0; i < 500; ++i) EXPECT_EQ(records[static_cast<size_t>(i)], Payload(i));
  EXPECT_EQ(stats.corrupt_records, 0u);
  EXPECT_EQ(stats.torn_tail_bytes, 0u);
}

TEST(RecordLog, TornTailAtEveryByteIsIgnoredAndTruncatedOnReopen) {
  const fs::path dir = testing::ScratchDir();
  const fs::path full = dir / "full.lclog";
  WriteRecords(full, 3);
  const uint64_t size = fs::file_size(full);
  const uint64_t last_record_bytes = 8 + Payload(2).size();
  for (uint64_t cut = size - last_record_bytes + 1; cut < size; ++cut) {
    const fs::path torn = dir / ("torn-" + std::to_string(cut) + ".lclog");
    fs::copy_file(full, torn);
    fs::resize_file(torn, cut);
    RecordLogStats stats;
    EXPECT_EQ(ReadAll(torn, &stats).size(), 2u) << "cut at " << cut;
    EXPECT_EQ(stats.torn_tail_bytes, cut - (size - last_record_bytes)) << "cut at " << cut;
    // A restarted recorder resumes after record 2, dropping the torn bytes.
    RecordWriter writer;
    std::string why;
    RecordLogResume resume;
    ASSERT_TRUE(writer.Open(torn, {}, &why, &resume)) << why;
    EXPECT_EQ(resume.stats.records, 2u);
    EXPECT_EQ(resume.torn_bytes_dropped, stats.torn_tail_bytes);
    EXPECT_TRUE(resume.set_aside.empty()) << "a torn record is not copied aside";
    ASSERT_TRUE(writer.Append(std::string("after restart"), &why));
    writer.Close();
    const std::vector<std::string> records = ReadAll(torn, &stats);
    ASSERT_EQ(records.size(), 3u);
    EXPECT_EQ(records[2], "after restart");
    EXPECT_EQ(stats.torn_tail_bytes, 0u);
  }
}

TEST(RecordLog, CorruptRecordInTheMiddleIsSkippedAndCounted) {
  const fs::path path = testing::ScratchDir() / "log.lclog";
  WriteRecords(path, 10);
  {
    // Flip one payload byte of record 4.
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    uint64_t offset = 8;
    for (int i = 0; i < 4; ++i) offset += 8 + Payload(i).size();
    f.seekp(static_cast<std::streamoff>(offset + 8 + 2));
    f.put('#');
  }
  RecordLogStats stats;
  const std::vector<std::string> records = ReadAll(path, &stats);
  ASSERT_EQ(records.size(), 9u);
  EXPECT_EQ(stats.corrupt_records, 1u);
  EXPECT_EQ(records[4], Payload(5));
}

TEST(RecordLog, RejectsAFileThatIsNotALog) {
  const fs::path path = testing::ScratchDir() / "not-a-log.txt";
  std::ofstream(path) << "hello world, not a log";
  RecordReader reader;
  std::string why;
  EXPECT_FALSE(reader.Open(path, &why));
  EXPECT_NE(why.find("bad magic"), std::string::npos) << why;
  RecordWriter writer;
  EXPECT_FALSE(writer.Open(path, {}, &why));
}

TEST(RecordLog, KillNineOfTheWriterLosesNoCompleteRecord) {
  const fs::path path = testing::ScratchDir() / "killed.lclog";
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    RecordWriter writer;
    std::string why;
    if (!writer.Open(path, {.every_records = 0, .every_ms = 0}, &why)) _exit(1);
    for (int i = 0;; ++i) {
      if (!writer.Append(Payload(i), &why)) _exit(2);
      if (i == 1000) {
        char c = 1;
        if (write(ready[1], &c, 1) != 1) _exit(3);
      }
    }
  }
  close(ready[1]);
  char c = 0;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  close(ready[0]);
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  RecordLogStats stats;
  const std::vector<std::string> records = ReadAll(path, &stats);
  ASSERT_GT(records.size(), 1000u);
  EXPECT_EQ(stats.corrupt_records, 0u);
  // Every record that reached the file is exactly the one written, in order: nothing complete was lost.
  for (size_t i = 0; i < records.size(); ++i) ASSERT_EQ(records[i], Payload(static_cast<int>(i))) << i;
}

}  // namespace
}  // namespace lightcap::wire
