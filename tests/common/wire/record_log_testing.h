// What the record-log tests share: reading a whole log back.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/wire/record_log.h"

namespace lightcap::wire::log_testing {

// Every record of the log at `path`, in order; *stats and *summary (when given) as the reader ends.
inline std::vector<std::string> ReadAll(const std::filesystem::path& path, RecordLogStats* stats = nullptr,
                                        std::string* summary = nullptr) {
  RecordReader reader;
  std::string why;
  EXPECT_TRUE(reader.Open(path, &why)) << why;
  std::vector<std::string> out;
  std::string payload;
  while (reader.Next(&payload)) out.push_back(payload);
  if (stats != nullptr) *stats = reader.stats();
  if (summary != nullptr) *summary = reader.Summary();
  return out;
}

}  // namespace lightcap::wire::log_testing
