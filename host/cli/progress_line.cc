#include "host/cli/progress_line.h"

#include <unistd.h>

#include <cstdio>

namespace lightcap::cli {

ProgressLine::ProgressLine() : terminal_(isatty(STDERR_FILENO) == 1) {}

void ProgressLine::Update(const std::string& stage, int done, int total, const std::string& detail) {
  const bool stage_done = total > 0 && done >= total;
  if (!terminal_) {
    if (stage_done) std::fprintf(stderr, "%s %d/%d\n", stage.c_str(), done, total);
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (!stage_done && now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  // Padded to a fixed width so that a shorter line does not leave characters of the last one.
  std::fprintf(stderr, "\r%-24s %d/%d %-48.48s", stage.c_str(), done, total, detail.c_str());
  if (stage_done) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace lightcap::cli
