// How the session-log fuzz target turns its input into log files (shared with the seed generator).
//
// Byte 0 is a set of flags, the rest is the content of the file(s):
//   kWithMagic    the file starts with the log magic (kRecordLogMagic), then the content;
//                 without it the content is the whole file (so bad magic and short files are reached)
//   kFixCrcs      every complete record's CRC is rewritten to the right value before the file is written, so
//                 the fuzzer reaches valid records (and SessionRecord parsing) without solving CRC32C
//   kTwoFiles     the content is split in the middle into two files, read in order by one SessionLogReader
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "common/wire/record_log.h"

namespace lightcap::fuzz {

enum RecordLogFlags : uint8_t { kWithMagic = 1, kFixCrcs = 2, kTwoFiles = 4 };

inline uint32_t GetU32(const std::string& s, size_t at) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data() + at);
  return uint32_t{p[0]} | (uint32_t{p[1]} << 8) | (uint32_t{p[2]} << 16) | (uint32_t{p[3]} << 24);
}

inline void PutU32(uint32_t v, std::string* s, size_t at) {
  for (int i = 0; i < 4; ++i) (*s)[at + static_cast<size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xffu);
}

// The framed record "u32 length | u32 crc32c | payload" (record_log.h).
inline std::string Frame(const std::string& payload) {
  std::string out(8, '\0');
  PutU32(static_cast<uint32_t>(payload.size()), &out, 0);
  PutU32(wire::Crc32c(payload.data(), payload.size()), &out, 4);
  return out + payload;
}

// The file contents an input stands for.
inline std::vector<std::string> FilesOf(const uint8_t* data, size_t size) {
  if (size == 0) return {std::string()};
  const uint8_t flags = data[0];
  const std::string content(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::vector<std::string> parts;
  if (flags & kTwoFiles) {
    parts = {content.substr(0, content.size() / 2), content.substr(content.size() / 2)};
  } else {
    parts = {content};
  }
  std::vector<std::string> files;
  for (std::string& part : parts) {
    std::string file = (flags & kWithMagic) ? std::string(wire::kRecordLogMagic, 8) + part : part;
    if ((flags & kFixCrcs) && file.size() >= 8 && std::memcmp(file.data(), wire::kRecordLogMagic, 8) == 0) {
      for (size_t at = 8; file.size() - at >= 8;) {
        const uint32_t length = GetU32(file, at);
        if (length > file.size() - at - 8) break;
        PutU32(wire::Crc32c(file.data() + at + 8, length), &file, at + 4);
        at += 8 + size_t{length};
      }
    }
    files.push_back(std::move(file));
  }
  return files;
}

}  // namespace lightcap::fuzz
