// Test support shared by every test binary: the real-data folder, seeded randomness, scratch folders.
#pragma once

#include <cstdint>
#include <filesystem>
#include <random>
#include <exception>
#include <string>

#include "common/base/error.h"

namespace lightcap::testing {

// The shared real-data folder: $LIGHTCAP_DATA_DIR, else <repo>/../shared/data. May not exist.
std::filesystem::path DataDir();

// <DataDir()>/<relative> if it exists; otherwise empty, and the caller should GTEST_SKIP() with
// MissingDataMessage(relative), which says what is missing and how to point at it.
std::filesystem::path FindData(const std::string& relative);
std::string MissingDataMessage(const std::string& relative);

// The repository root ($LIGHTCAP_SOURCE_DIR set by ctest, else the compile-time source dir).
std::filesystem::path SourceDir();

// A seed keyed on the running test's full name (PoseLib style), overridable with $LIGHTCAP_TEST_SEED.
// The seed is recorded as a test property ("seed") so a failure names it.
uint64_t TestSeed();

// A generator seeded with TestSeed().
std::mt19937_64 TestRng();

// A fresh, empty folder under the system temp dir named after the running test; removed by the caller or left
// for inspection when the test fails.
std::filesystem::path ScratchDir();

// The exit code, stdout and stderr (captured apart) of `command_line` run through the shell (/bin/sh -c).
struct CommandResult {
  int exit_code = -1;  // -1 when the process did not exit normally or could not start
  std::string out, err;
};
CommandResult RunCommand(const std::string& command_line);

// The message of the InputError `fn` throws: "no exception" when it throws nothing, "unexpected exception: ..."
// when it throws something else, so that a comparison with the expected one-line message fails visibly.
template <typename Fn>
std::string ErrorOf(Fn&& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("unexpected exception: ") + e.what();
  }
  return "no exception";
}

}  // namespace lightcap::testing

// Skips the running test with a visible message when real data is missing.
#define LIGHTCAP_REQUIRE_DATA(var, relative)                                      \
  const std::filesystem::path var = ::lightcap::testing::FindData(relative);      \
  if (var.empty()) GTEST_SKIP() << ::lightcap::testing::MissingDataMessage(relative)
