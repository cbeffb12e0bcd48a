// Every committed fuzz seed (tests/fuzz/corpus/<target>/*) through every reader's contract check
// (tests/fuzz/reader_contract.h): the contract of docs/fuzzing.md holds in the ordinary test run, without libFuzzer,
// for the real outputs the seeds were made from and for every input a fuzzer once broke a reader with.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/reader_contract.h"
#include "tests/testing/test_support.h"

namespace lightcap::fuzz {
namespace {

namespace fs = std::filesystem;

struct Reader {
  const char* name;  // the fuzz target and its corpus folder
  Verdict (*check)(std::string_view);
};

const std::vector<Reader>& Readers() {
  static const std::vector<Reader> readers = {
      {"studio", CheckStudio},           {"session", CheckSession},
      {"truth", CheckTruth},             {"captures", CheckCaptures},
      {"blobs", CheckBlobs},             {"response", CheckResponse},
      {"handeye_points", CheckHandEyePoints}, {"calibration", CheckCalibration},
      {"lights", CheckLights},           {"probe_poses", CheckProbePoses},
      {"hand_eye", CheckHandEye},        {"radiometric", CheckRadiometric},
      {"serve_json", CheckServeJson},    {"control", CheckControlRequest},
      {"image", CheckImage},             {"blob_pixels", CheckBlobPixels},
      {"scenario", CheckScenario},       {"edge_config", CheckEdgeConfig},
      {"multiview", CheckMultiview},
  };
  return readers;
}

fs::path CorpusDir() { return testing::SourceDir() / "tests" / "fuzz" / "corpus"; }

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Every reader has its corpus folder with at least one seed, and no folder is there without its reader.
TEST(ReaderContract, EveryReaderHasSeedsAndEveryCorpusAReader) {
  for (const Reader& r : Readers()) {
    const fs::path dir = CorpusDir() / r.name;
    ASSERT_TRUE(fs::is_directory(dir)) << dir;
    EXPECT_FALSE(fs::is_empty(dir)) << dir;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(CorpusDir())) {
    const std::string name = e.path().filename().string();
    bool known = false;
    for (const Reader& r : Readers()) known = known || name == r.name;
    EXPECT_TRUE(known) << "a corpus folder without a reader: " << e.path();
  }
}

// Each seed, in its own reader and in every other one (a studio.yaml given as a lights.json, an image as a
// scenario, ...): the contract holds for all. The seeds made from real outputs (named valid-*) are read by their
// own reader, so the contract is checked on what the reader accepts as well as on what it refuses.
TEST(ReaderContract, EverySeedInEveryReader) {
  size_t seeds = 0;
  for (const Reader& own : Readers()) {
    for (const fs::directory_entry& e : fs::directory_iterator(CorpusDir() / own.name)) {
      const std::string bytes = ReadBytes(e.path());
      ++seeds;
      const long long before = AcceptedReads();
      EXPECT_EQ(own.check(bytes), "") << "reader " << own.name << " on " << e.path();
      if (e.path().filename().string().rfind("valid-", 0) == 0) {
        EXPECT_GT(AcceptedReads(), before) << "reader " << own.name << " refuses its real-output seed " << e.path();
      }
      for (const Reader& r : Readers()) {
        if (&r == &own) continue;
        EXPECT_EQ(r.check(bytes), "") << "reader " << r.name << " on " << e.path();
      }
    }
  }
  EXPECT_GE(seeds, Readers().size());
}

}  // namespace
}  // namespace lightcap::fuzz
