// Test support: data folder lookup, seeds keyed on the test name, scratch folders.
#include "tests/testing/test_support.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

namespace lightcap::testing {

std::filesystem::path SourceDir() {
  if (const char* env = std::getenv("LIGHTCAP_SOURCE_DIR"); env != nullptr && *env != '\0') return env;
#ifdef LIGHTCAP_SOURCE_DIR_DEFAULT
  return LIGHTCAP_SOURCE_DIR_DEFAULT;
#else
  return std::filesystem::current_path();
#endif
}

std::filesystem::path DataDir() {
  if (const char* env = std::getenv("LIGHTCAP_DATA_DIR"); env != nullptr && *env != '\0') return env;
  return SourceDir() / ".." / "shared" / "data";
}

std::filesystem::path FindData(const std::string& relative) {
  std::filesystem::path p = DataDir() / relative;
  std::error_code ec;
  return std::filesystem::exists(p, ec) ? p : std::filesystem::path();
}

std::string MissingDataMessage(const std::string& relative) {
  return "real data '" + relative + "' not found under " + DataDir().string() +
         " (set LIGHTCAP_DATA_DIR to the shared data folder to run this test)";
}

uint64_t TestSeed() {
  if (const char* env = std::getenv("LIGHTCAP_TEST_SEED"); env != nullptr && *env != '\0') {
    return std::strtoull(env, nullptr, 10);
  }
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto* suite = ::testing::UnitTest::GetInstance()->current_test_suite();
  // In a suite's SetUpTestSuite there is no test yet: the suite's name and this process's id.
  std::string name = info != nullptr    ? std::string(info->test_suite_name()) + "." + info->name()
                     : suite != nullptr ? std::string(suite->name()) + "-" + std::to_string(::getpid())
                                        : "no-test-" + std::to_string(::getpid());
  // FNV-1a: stable across compilers and runs (std::hash is not).
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : name) {
    h ^= c;
    h *= 1099511628211ull;
  }
  ::testing::Test::RecordProperty("seed", std::to_string(h));
  return h;
}

std::mt19937_64 TestRng() { return std::mt19937_64(TestSeed()); }

std::filesystem::path ScratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const auto* suite = ::testing::UnitTest::GetInstance()->current_test_suite();
  // In a suite's SetUpTestSuite there is no test yet: the suite's name and this process's id.
  std::string name = info != nullptr    ? std::string(info->test_suite_name()) + "." + info->name()
                     : suite != nullptr ? std::string(suite->name()) + "-" + std::to_string(::getpid())
                                        : "no-test-" + std::to_string(::getpid());
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  std::filesystem::path dir = std::filesystem::temp_directory_path() / ("lightcap-test-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

CommandResult RunCommand(const std::string& command_line) {
  const std::string err_file =
      (std::filesystem::temp_directory_path() / ("lightcap-test-stderr-" + std::to_string(::getpid()))).string();
  CommandResult result;
  FILE* pipe = ::popen((command_line + " 2>" + err_file).c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream err(err_file);
  result.err.assign(std::istreambuf_iterator<char>(err), std::istreambuf_iterator<char>());
  std::filesystem::remove(err_file);
  return result;
}

}  // namespace lightcap::testing
