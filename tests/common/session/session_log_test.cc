// Tests of the session log: records written are read back in file-name order; damage is counted, not returned.
#include "common/session/session_log.h"

#include <gtest/gtest.h>

#include <fstream>

#include "common/base/error.h"
#include "tests/testing/test_support.h"

namespace lightcap::session {
namespace {

v1::SessionRecord PhaseRecord(int64_t t, bool begin) {
  v1::SessionRecord r;
  r.set_host_timestamp_ns(t);
  r.mutable_phase()->set_phase(v1::PHASE_CALIBRATION);
  r.mutable_phase()->set_begin(begin);
  return r;
}

TEST(SessionLog, ReadsEveryFileInNameOrder) {
  const SessionPaths paths(testing::ScratchDir());
  std::filesystem::create_directories(paths.LogDir());
  {
    SessionLogWriter second(paths.LogDir() / "features-0001.lclog");
    second.Append(PhaseRecord(3, false));
    second.Close();
    SessionLogWriter first(paths.FeaturesLog());
    first.Append(PhaseRecord(1, true));
    first.Append(PhaseRecord(2, true));
    first.Close();
    EXPECT_EQ(first.records_written(), 2u);
  }
  std::ofstream(paths.LogDir() / "notes.txt") << "not a log";
  SessionLogReader reader(paths);
  ASSERT_EQ(reader.files().size(), 2u);
  EXPECT_EQ(reader.files()[0].filename(), "features-0001.lclog");  // '-' sorts before '.'
  std::vector<int64_t> times;
  v1::SessionRecord r;
  while (reader.Next(&r)) times.push_back(r.host_timestamp_ns());
  EXPECT_EQ(times, (std::vector<int64_t>{3, 1, 2}));
  EXPECT_EQ(reader.records(), 3u);
  EXPECT_EQ(reader.Summary(), "2 files, 3 records, 0 undecodable, 0 corrupt, torn tail 0 bytes");
}

TEST(SessionLog, CountsUndecodableRecordsAndTornTails) {
  const SessionPaths paths(testing::ScratchDir());
  std::filesystem::create_directories(paths.LogDir());
  {
    wire::RecordWriter raw;
    std::string why;
    ASSERT_TRUE(raw.Open(paths.FeaturesLog(), {}, &why)) << why;
    std::string good;
    ASSERT_TRUE(PhaseRecord(5, true).SerializeToString(&good));
    ASSERT_TRUE(raw.Append(good, &why));
    ASSERT_TRUE(raw.Append(std::string("\xff\xff\xff", 3), &why));  // CRC fine, not a SessionRecord
    raw.Close();
  }
  std::ofstream(paths.FeaturesLog(), std::ios::app | std::ios::binary) << std::string("\x10\x00\x00", 3);  // torn
  SessionLogReader reader(paths);
  v1::SessionRecord r;
  ASSERT_TRUE(reader.Next(&r));
  EXPECT_EQ(r.host_timestamp_ns(), 5);
  EXPECT_FALSE(reader.Next(&r));
  EXPECT_EQ(reader.undecodable(), 1u);
  EXPECT_EQ(reader.torn_tail_bytes(), 3u);
}

TEST(SessionLog, NotALogIsAnInputError) {
  const SessionPaths paths(testing::ScratchDir());
  std::filesystem::create_directories(paths.LogDir());
  std::ofstream(paths.FeaturesLog()) << "hello";
  SessionLogReader reader(paths);
  v1::SessionRecord r;
  try {
    (void)reader.Next(&r);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), paths.FeaturesLog().string() + ": not a lightcap session log (bad magic)");
  }
}

TEST(SessionLog, NoLogFolderReadsNothing) {
  SessionLogReader reader(SessionPaths(testing::ScratchDir() / "missing"));
  v1::SessionRecord r;
  EXPECT_FALSE(reader.Next(&r));
  EXPECT_TRUE(reader.files().empty());
}

}  // namespace
}  // namespace lightcap::session
