// Logging facade: one category per module, levels from the LIGHTCAP_LOG environment variable, rate limiting.
//
//   LIGHTCAP_LOG="info"                      every category at info and above (the default is "info")
//   LIGHTCAP_LOG="warning,calib=debug"       warnings everywhere, calib at debug
//
//   namespace { lightcap::LogCategory kLog("calib"); }
//   LC_LOG(kLog, Info) << "bundle adjustment: " << n << " residuals";
//
// Lines go to stderr as "lightcap[calib] I: text", whole (one write per line, safe across threads). Hot loops
// use a RateLimiter so that a condition that repeats every frame costs one line per interval, with a count.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <sstream>
#include <string>

namespace lightcap {

enum class LogLevel : int { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kOff = 4 };

// Parses "debug", "info", "warning"/"warn", "error", "off"; false for anything else.
bool ParseLogLevel(const std::string& text, LogLevel* level);

// A named log category. Construct once per module (a namespace-scope constant); cheap to query.
class LogCategory {
 public:
  explicit LogCategory(const char* name);
  const char* name() const { return name_; }
  bool Enabled(LogLevel level) const { return static_cast<int>(level) >= static_cast<int>(Threshold()); }
  LogLevel Threshold() const;

 private:
  const char* name_;
};

// Overrides the environment for every category (tests, --verbose flags).
void SetGlobalLogLevel(LogLevel level);

class LogMessage {
 public:
  LogMessage(const LogCategory& category, LogLevel level);
  ~LogMessage();
  LogMessage(const LogMessage&) = delete;
  LogMessage& operator=(const LogMessage&) = delete;
  std::ostream& stream() { return stream_; }

 private:
  const LogCategory& category_;
  LogLevel level_;
  std::ostringstream stream_;
};

// Allows one event per interval and counts the ones it suppressed (thread-safe).
//   if (uint64_t suppressed; limiter.Allow(&suppressed)) LC_LOG(kLog, Warning) << ... << suppressed << " more";
class RateLimiter {
 public:
  explicit RateLimiter(std::chrono::milliseconds interval) : interval_ns_(interval.count() * 1000000) {}
  // True when this event may be logged; *suppressed = events refused since the last allowed one.
  bool Allow(uint64_t* suppressed);

 private:
  int64_t interval_ns_;
  std::atomic<int64_t> next_allowed_ns_{0};
  std::atomic<uint64_t> suppressed_{0};
};

}  // namespace lightcap

#define LC_LOG(category, severity)                                          \
  if (!(category).Enabled(::lightcap::LogLevel::k##severity)) {             \
  } else                                                                     \
    ::lightcap::LogMessage((category), ::lightcap::LogLevel::k##severity).stream()
