// One progress line on stderr for the CLI's long stages (docs/cli.md "Progress").
//
// On a terminal the line is rewritten in place ('\r'), at most every 200 ms and always at the end of a stage; when
// stderr is a file or a pipe (CI logs, `2> log`) only the finished stage is written, one line each, so that logs
// hold no carriage-return clutter.
#pragma once

#include <chrono>
#include <string>

namespace lightcap::cli {

class ProgressLine {
 public:
  ProgressLine();
  // `stage` done of total; `detail` (may be empty) follows the count on a terminal.
  void Update(const std::string& stage, int done, int total, const std::string& detail = {});

 private:
  bool terminal_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace lightcap::cli
