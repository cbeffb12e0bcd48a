// Session log damage: resynchronisation past a damaged length or payload, torn and garbage tails cut on reopen
// (and copied aside when they could matter), the reader against an independent naive walk on random damage, and
// bounded work on adversarial garbage.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "common/session/session_log.h"
#include "common/wire/record_log.h"
#include "tests/common/wire/record_log_testing.h"
#include "tests/fuzz/record_log_walk.h"
#include "tests/testing/test_support.h"

namespace lightcap::wire {
namespace {

namespace fs = std::filesystem;

// Lengths vary over 9..~300 bytes so that records straddle the reader's 256-byte CRC checkpoints.
std::string Payload(int i) {
  return "record-" + std::to_string(i) +
         std::string(static_cast<size_t>((i * 37) % 293), static_cast<char>('a' + i % 26));
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good());
}

using fuzz::GetU32;

void PutU32(uint32_t v, std::string* s, uint64_t at) {
  for (int i = 0; i < 4; ++i) (*s)[at + static_cast<uint64_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xffu);
}

std::string Frame(const std::string& payload) {
  std::string out(8, '\0');
  PutU32(static_cast<uint32_t>(payload.size()), &out, 0);
  PutU32(Crc32c(payload.data(), payload.size()), &out, 4);
  return out + payload;
}

// Writes records 0..count-1 with the writer; returns each record's offset (and the file size last).
std::vector<uint64_t> WriteRecords(const fs::path& path, int count, int first = 0) {
  RecordWriter writer;
  std::string why;
  EXPECT_TRUE(writer.Open(path, {}, &why)) << why;
  for (int i = first; i < first + count; ++i) EXPECT_TRUE(writer.Append(Payload(i), &why)) << why;
  writer.Close();
  std::vector<uint64_t> offsets{8};
  for (int i = 0; i < count; ++i) offsets.push_back(offsets.back() + 8 + Payload(first + i).size());
  return offsets;
}

using log_testing::ReadAll;

std::vector<std::string> Payloads(int from, int to, int except = -1) {
  std::vector<std::string> out;
  for (int i = from; i < to; ++i)
    if (i != except) out.push_back(Payload(i));
  return out;
}

std::vector<fs::path> DamagedCopies(const fs::path& log) {
  std::vector<fs::path> out;
  for (const fs::directory_entry& e : fs::directory_iterator(log.parent_path()))
    if (e.path().filename().string().rfind(log.filename().string() + ".damaged-", 0) == 0) out.push_back(e.path());
  return out;
}

// Opening `log` (= clean + tail) with `writer` cuts the tail after copying it aside byte for byte.
void ExpectOpenSetsAside(const fs::path& log, const std::string& tail, const std::string& clean, RecordWriter* writer) {
  std::string why;
  RecordLogResume resume;
  ASSERT_TRUE(writer->Open(log, {}, &why, &resume)) << why;
  EXPECT_EQ(resume.torn_bytes_dropped, tail.size());
  ASSERT_FALSE(resume.set_aside.empty());
  EXPECT_EQ(ReadBytes(resume.set_aside), tail);
  EXPECT_EQ(ReadBytes(log), clean);
}

// (a) A damaged length field in the middle of 1000 records costs that record only; a reopen keeps everything.
class DamagedLength : public ::testing::TestWithParam<uint32_t> {};

TEST_P(DamagedLength, CostsOneRecordAndAReopenLosesNothing) {
  const fs::path log = testing::ScratchDir() / "log.lclog";
  const std::vector<uint64_t> at = WriteRecords(log, 1000);
  std::string bytes = ReadBytes(log);
  // GetParam(): > kMaxRecordBytes, <= kMaxRecordBytes but past the end, 0, or plausible (fits) but wrong.
  const uint32_t length = GetParam() == 1 ? GetU32(bytes, at[500]) + 1000 : GetParam();
  PutU32(length, &bytes, at[500]);
  WriteBytes(log, bytes);

  RecordLogStats stats;
  std::string summary;
  EXPECT_EQ(ReadAll(log, &stats, &summary), Payloads(0, 1000, 500));
  EXPECT_EQ(stats.records, 999u);
  EXPECT_EQ(stats.corrupt_records, 1u);
  EXPECT_EQ(stats.damaged_bytes, at[501] - at[500]);
  EXPECT_EQ(stats.torn_tail_bytes, 0u);
  EXPECT_NE(summary.find("999 records, 1 corrupt (" + std::to_string(at[501] - at[500]) + " bytes skipped)"),
            std::string::npos)
      << summary;

  // A restarted recorder: nothing cut, nothing set aside, the damage stays in place and appends go after it.
  {
    RecordWriter writer;
    std::string why;
    RecordLogResume resume;
    ASSERT_TRUE(writer.Open(log, {}, &why, &resume)) << why;
    EXPECT_EQ(resume.stats.records, 999u);
    EXPECT_EQ(resume.stats.damaged_bytes, at[501] - at[500]);
    EXPECT_EQ(resume.torn_bytes_dropped, 0u);
    EXPECT_TRUE(resume.set_aside.empty());
    EXPECT_EQ(fs::file_size(log), bytes.size());
    for (int i = 1000; i < 1010; ++i) ASSERT_TRUE(writer.Append(Payload(i), &why)) << why;
  }
  EXPECT_EQ(ReadBytes(log).substr(0, bytes.size()), bytes);
  EXPECT_EQ(ReadAll(log, &stats), Payloads(0, 1010, 500));
  EXPECT_EQ(stats.corrupt_records, 1u);
  EXPECT_EQ(stats.torn_tail_bytes, 0u);
  EXPECT_TRUE(DamagedCopies(log).empty());
}

INSTANTIATE_TEST_SUITE_P(RecordLog, DamagedLength,
                         ::testing::Values(0xfffffff0u, kMaxRecordBytes - 8, 0u, 1u /* = plausible, see above */));

// (b) Flipped payload bytes: that record is skipped and counted, every other one returned.
TEST(RecordLogDamage, FlippedPayloadBytesCostThatRecordOnly) {
  const fs::path log = testing::ScratchDir() / "log.lclog";
  const std::vector<uint64_t> at = WriteRecords(log, 1000);
  std::string bytes = ReadBytes(log);
  for (uint64_t k = 0; k < 3; ++k) bytes[at[300] + 8 + 2 + k] ^= 0x5a;
  bytes[at[701] - 1] ^= 0x01;  // the last payload byte of record 700
  WriteBytes(log, bytes);
  RecordLogStats stats;
  std::vector<std::string> want = Payloads(0, 1000, 300);
  want.erase(std::find(want.begin(), want.end(), Payload(700)));
  EXPECT_EQ(ReadAll(log, &stats), want);
  EXPECT_EQ(stats.corrupt_records, 2u);
  EXPECT_EQ(stats.damaged_bytes, (at[301] - at[300]) + (at[701] - at[700]));
  EXPECT_EQ(stats.torn_tail_bytes, 0u);
}

// A zeroed 4 KiB block from the middle of a record: the records it touches are lost, none after it.
TEST(RecordLogDamage, ZeroedBlockCostsOnlyTheRecordsItTouches) {
  const fs::path log = testing::ScratchDir() / "log.lclog";
  const std::vector<uint64_t> at = WriteRecords(log, 1000);
  std::string bytes = ReadBytes(log);
  const uint64_t from = at[400] + 20, to = from + 4096;
  std::fill(bytes.begin() + static_cast<std::ptrdiff_t>(from), bytes.begin() + static_cast<std::ptrdiff_t>(to), '\0');
  WriteBytes(log, bytes);
  const int first_intact = static_cast<int>(std::lower_bound(at.begin(), at.end(), to) - at.begin());
  std::vector<std::string> want = Payloads(0, 400);
  const std::vector<std::string> after = Payloads(first_intact, 1000);
  want.insert(want.end(), after.begin(), after.end());
  RecordLogStats stats;
  EXPECT_EQ(ReadAll(log, &stats), want);
  EXPECT_EQ(stats.corrupt_records, 1u);
  EXPECT_EQ(stats.damaged_bytes, at[static_cast<size_t>(first_intact)] - at[400]);
}

// (c) A torn last record is cut on reopen; it is the torn record of a crash, so no copy is kept...
TEST(RecordLogDamage, TornLastRecordIsCutWithoutACopy) {
  const fs::path log = testing::ScratchDir() / "log.lclog";
  const std::vector<uint64_t> at = WriteRecords(log, 100);
  const std::string bytes = ReadBytes(log);
  WriteBytes(log, bytes.substr(0, at[99] + 8 + 5));
  RecordWriter writer;
  std::string why;
  RecordLogResume resume;
  ASSERT_TRUE(writer.Open(log, {}, &why, &resume)) << why;
  EXPECT_EQ(resume.stats.records, 99u);
  EXPECT_EQ(resume.torn_bytes_dropped, 8u + 5u);
  EXPECT_TRUE(resume.set_aside.empty());
  EXPECT_TRUE(DamagedCopies(log).empty());
  EXPECT_EQ(ReadBytes(log), bytes.substr(0, at[99]));
  ASSERT_TRUE(writer.Append(std::string("after restart"), &why)) << why;
  writer.Close();
  RecordLogStats stats;
  std::vector<std::string> want = Payloads(0, 99);
  want.push_back("after restart");
  EXPECT_EQ(ReadAll(log, &stats), want);
  EXPECT_EQ(stats.torn_tail_bytes, 0u);
}

// ... but a torn record larger than kTornTailDropLimit is copied aside, byte for byte, before the cut.
TEST(RecordLogDamage, LargeTornRecordIsSetAsideExactly) {
  const fs::path log = testing::ScratchDir() / "log.lclog";
  const std::vector<uint64_t> at = WriteRecords(log, 50);
  const std::string big(3 * kTornTailDropLimit, 'B');
  {
    RecordWriter writer;
    std::string why;
    ASSERT_TRUE(writer.Open(log, {}, &why)) << why;
    ASSERT_TRUE(writer.Append(big, &why)) << why;
  }
  const std::string bytes = ReadBytes(log);
  const uint64_t cut = at[50] + 8 + 2 * kTornTailDropLimit;
  WriteBytes(log, bytes.substr(0, cut));
  RecordWriter writer;
  std::string why;
  RecordLogResume resume;
  ASSERT_TRUE(writer.Open(log, {}, &why, &resume)) << why;
  EXPECT_EQ(resume.torn_bytes_dropped, cut - at[50]);
  ASSERT_FALSE(resume.set_aside.empty());
  EXPECT_EQ(resume.set_aside.parent_path(), log.parent_path());
  EXPECT_EQ(DamagedCopies(log), std::vector<fs::path>{resume.set_aside});
  EXPECT_EQ(ReadBytes(resume.set_aside), bytes.substr(at[50], cut - at[50]));
  EXPECT_EQ(ReadBytes(log), bytes.substr(0, at[50]));
}

// (d) Garbage after the last record, larger than the limit: copied aside exactly, the log back to its records.
TEST(RecordLogDamage, GarbageTailIsSetAsideExactly) {
  const fs::path log = testing::ScratchDir() / "log.lclog";
  WriteRecords(log, 200);
  const std::string clean = ReadBytes(log);
  std::mt19937_64 rng = testing::TestRng();
  std::string garbage(kTornTailDropLimit + 4000, '\0');
  for (char& c : garbage) c = static_cast<char>(rng() & 0xffu);
  WriteBytes(log, clean + garbage);
  RecordLogStats stats;
  EXPECT_EQ(ReadAll(log, &stats), Payloads(0, 200));
  EXPECT_EQ(stats.torn_tail_bytes, garbage.size());
  {
    RecordWriter writer;
    ExpectOpenSetsAside(log, garbage, clean, &writer);
    std::string why;
    ASSERT_TRUE(writer.Append(Payload(200), &why)) << why;
  }
  EXPECT_EQ(ReadAll(log, &stats), Payloads(0, 201));
  EXPECT_EQ(DamagedCopies(log).size(), 1u);
}

// Small garbage that is not the start of one record is kept too: only a crash's torn record goes uncopied.
TEST(RecordLogDamage, SmallGarbageThatIsNotATornRecordIsSetAside) {
  const fs::path log = testing::ScratchDir() / "log.lclog";
  WriteRecords(log, 20);
  const std::string clean = ReadBytes(log);
  const std::string garbage = "this is not a record, just text";  // length field "this" > kMaxRecordBytes
  WriteBytes(log, clean + garbage);
  RecordWriter writer;
  ExpectOpenSetsAside(log, garbage, clean, &writer);
}

// A tail that cannot be copied aside is not cut: Open fails and the file is untouched. (A 240-character log name
// leaves no room for ".damaged-<19 digits>" within NAME_MAX = 255, so the copy cannot be created, even by root.)
TEST(RecordLogDamage, TailThatCannotBeCopiedIsNotCut) {
  const fs::path log = testing::ScratchDir() / (std::string(234, 'n') + ".lclog");
  WriteRecords(log, 20);
  const std::string bytes = ReadBytes(log) + std::string(kTornTailDropLimit + 1, 'G');
  WriteBytes(log, bytes);
  RecordWriter writer;
  std::string why;
  EXPECT_FALSE(writer.Open(log, {}, &why));
  EXPECT_NE(why.find("cannot create the copy of the damaged tail"), std::string::npos) << why;
  EXPECT_EQ(ReadBytes(log), bytes);
  EXPECT_FALSE(writer.is_open());
}

// The reader against the naive walk on random damage of every kind (flips, zeroed and random blocks, inserted and
// deleted bytes, damaged lengths), with records up to 300 KB so that resyncs cross many checkpoints.
TEST(RecordLogDamage, ReaderMatchesTheNaiveWalkOnRandomDamage) {
  const fs::path dir = testing::ScratchDir();
  std::mt19937_64 rng = testing::TestRng();
  const auto uniform = [&](uint64_t n) { return n == 0 ? 0 : rng() % n; };
  std::string pool(1 << 20, '\0');  // payloads are slices of it: text with a random byte in four
  for (char& c : pool) c = static_cast<char>(uniform(4) == 0 ? rng() : 'a' + uniform(3));
  uint64_t resyncs = 0, torn_files = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string file(kRecordLogMagic, 8);
    const int records = 1 + static_cast<int>(uniform(60));
    for (int i = 0; i < records; ++i) {
      const uint64_t size = uniform(10) == 0 ? uniform(300000) : uniform(700);
      file += Frame(pool.substr(uniform(pool.size() - size), size));
    }
    for (uint64_t d = 0, n = 1 + uniform(4); d < n; ++d) {
      const uint64_t at = 8 + uniform(file.size() - 8);
      const uint64_t len = std::min<uint64_t>(1 + uniform(uniform(2) ? 16 : 3000), file.size() - at);
      switch (uniform(6)) {
        case 0: file[at] ^= static_cast<char>(1 + uniform(255)); break;
        case 1: std::fill_n(file.begin() + static_cast<std::ptrdiff_t>(at), len, '\0'); break;
        case 2:
          for (uint64_t k = 0; k < len; ++k) file[at + k] = static_cast<char>(rng());
          break;
        case 3: file.insert(at, std::string(len, static_cast<char>(rng()))); break;
        case 4: file.erase(at, len); break;
        default:
          if (file.size() - at >= 4) PutU32(static_cast<uint32_t>(rng() >> uniform(32)), &file, at);
      }
    }
    if (uniform(4) == 0) file.resize(8 + uniform(file.size() - 8));
    const fs::path log = dir / ("trial-" + std::to_string(trial) + ".lclog");
    WriteBytes(log, file);
    const fuzz::LogWalk want = fuzz::Walk(file);  // the documented rule, walked naively
    RecordLogStats stats;
    ASSERT_EQ(ReadAll(log, &stats), want.records) << "trial " << trial;
    ASSERT_EQ(stats.corrupt_records, want.corrupt) << "trial " << trial;
    ASSERT_EQ(stats.damaged_bytes, want.damaged) << "trial " << trial;
    ASSERT_EQ(stats.torn_tail_bytes, want.torn) << "trial " << trial;
    uint64_t record_bytes = 0;
    for (const std::string& r : want.records) record_bytes += 8 + r.size();
    ASSERT_EQ(8 + record_bytes + stats.damaged_bytes + stats.torn_tail_bytes, file.size()) << "trial " << trial;
    resyncs += want.corrupt;
    torn_files += want.torn > 0 ? 1 : 0;
    fs::remove(log);
  }
  EXPECT_GT(resyncs, 200u);  // the trials do exercise the resync, not only the clean path
  EXPECT_GT(torn_files, 50u);
}

// Work stays bounded where every offset's length looks plausible: 1 MB of the bytes 00 00 08 00 repeated puts a
// 512 KiB length at every fourth offset (and 2 KiB, 8 at others). A fresh CRC per candidate would cost ~10^11
// byte steps (minutes); the prefix CRCs take well under a second.
TEST(RecordLogDamage, ResyncWorkIsBoundedOnAdversarialGarbage) {
  const fs::path log = testing::ScratchDir() / "log.lclog";
  std::string file(kRecordLogMagic, 8);
  for (int i = 0; i < (1 << 18); ++i) file += std::string("\x00\x00\x08\x00", 4);
  const uint64_t garbage = file.size() - 8;
  file += Frame("the record after the garbage");
  WriteBytes(log, file);
  const auto start = std::chrono::steady_clock::now();
  RecordLogStats stats;
  EXPECT_EQ(ReadAll(log, &stats), std::vector<std::string>{"the record after the garbage"});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(stats.corrupt_records, 1u);
  EXPECT_EQ(stats.damaged_bytes, garbage);
  EXPECT_LT(seconds, 10.0);
  std::printf("adversarial resync over %llu bytes: %.3f s\n", static_cast<unsigned long long>(garbage), seconds);
}

// The session reader adds the damage up and says so.
TEST(RecordLogDamage, SessionReaderReportsTheSkippedBytes) {
  const fs::path log = testing::ScratchDir() / "features.lclog";
  std::string bytes(kRecordLogMagic, 8);
  v1::SessionRecord record;
  for (int i = 1; i <= 3; ++i) {
    record.set_host_timestamp_ns(i);
    bytes += Frame(record.SerializeAsString());
  }
  const uint64_t second = 8 + (bytes.size() - 8) / 3;
  bytes[second + 8] ^= 0x10;  // the second record's payload
  WriteBytes(log, bytes);
  session::SessionLogReader reader(std::vector<fs::path>{log});
  std::vector<int64_t> times;
  while (reader.Next(&record)) times.push_back(record.host_timestamp_ns());
  EXPECT_EQ(times, (std::vector<int64_t>{1, 3}));
  EXPECT_EQ(reader.corrupt_records(), 1u);
  EXPECT_EQ(reader.damaged_bytes(), (bytes.size() - 8) / 3);
  EXPECT_EQ(reader.Summary(), "1 file, 2 records, 0 undecodable, 1 corrupt (" +
                                  std::to_string((bytes.size() - 8) / 3) + " bytes skipped), torn tail 0 bytes");
}

}  // namespace
}  // namespace lightcap::wire
