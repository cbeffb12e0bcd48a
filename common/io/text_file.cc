// Whole-file text reading and replacement through a temporary file.
#include "common/io/text_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <system_error>

#include "common/base/error.h"

namespace lightcap {
namespace {

using File = std::unique_ptr<std::FILE, int (*)(std::FILE*)>;

File Open(const std::filesystem::path& path, const char* mode) {
  return File(std::fopen(path.c_str(), mode), &std::fclose);
}

std::string Reason(int err) { return std::strerror(err); }

}  // namespace

std::string ReadTextFile(const std::filesystem::path& path) {
  const std::string name = path.string();
  File file = Open(path, "rb");
  if (file == nullptr) throw InputError({name, 0, ""}, "cannot open file: " + Reason(errno));
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const std::size_t n = std::fread(buf, 1, sizeof(buf), file.get());
    text.append(buf, n);
    if (n < sizeof(buf)) break;
  }
  if (std::ferror(file.get())) throw InputError({name, 0, ""}, "cannot read file: " + Reason(errno));
  return text;
}

void WriteTextFileAtomically(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  const auto fail = [&tmp](const std::string& what, int err) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw InputError({tmp.string(), 0, ""}, what + Reason(err));
  };
  {
    File file = Open(tmp, "wb");
    if (file == nullptr) fail("cannot write file: ", errno);
    if (std::fwrite(text.data(), 1, text.size(), file.get()) != text.size() || std::fflush(file.get()) != 0) {
      const int err = errno;
      file.reset();
      fail("cannot write file: ", err);
    }
    if (std::fclose(file.release()) != 0) fail("cannot write file: ", errno);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw InputError({path.string(), 0, ""}, "cannot replace file: " + ec.message());
  }
}

}  // namespace lightcap
