// Logging facade implementation: environment-driven thresholds, whole-line writes to stderr.
#include "common/base/log.h"

#include <unistd.h>

#include <cstdlib>
#include <ctime>
#include <map>
#include <mutex>

namespace lightcap {
namespace {

struct LogConfig {
  LogLevel default_level = LogLevel::kInfo;
  std::map<std::string, LogLevel> per_category;
  bool overridden = false;
  LogLevel override_level = LogLevel::kInfo;
};

LogConfig ParseEnvironment() {
  LogConfig config;
  const char* env = std::getenv("LIGHTCAP_LOG");
  if (env == nullptr) return config;
  std::string text(env);
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    std::string item = text.substr(start, end - start);
    size_t eq = item.find('=');
    LogLevel level;
    if (eq == std::string::npos) {
      if (ParseLogLevel(item, &level)) config.default_level = level;
    } else if (ParseLogLevel(item.substr(eq + 1), &level)) {
      config.per_category[item.substr(0, eq)] = level;
    }
    start = end + 1;
  }
  return config;
}

LogConfig& Config() {
  static LogConfig config = ParseEnvironment();
  return config;
}

std::mutex& OutputMutex() {
  static std::mutex mutex;
  return mutex;
}

char LevelLetter(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug: return 'D';
    case LogLevel::kInfo: return 'I';
    case LogLevel::kWarning: return 'W';
    case LogLevel::kError: return 'E';
    case LogLevel::kOff: break;
  }
  return '?';
}

int64_t MonotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

bool ParseLogLevel(const std::string& text, LogLevel* level) {
  if (text == "debug") *level = LogLevel::kDebug;
  else if (text == "info") *level = LogLevel::kInfo;
  else if (text == "warning" || text == "warn") *level = LogLevel::kWarning;
  else if (text == "error") *level = LogLevel::kError;
  else if (text == "off") *level = LogLevel::kOff;
  else return false;
  return true;
}

LogCategory::LogCategory(const char* name) : name_(name) {}

LogLevel LogCategory::Threshold() const {
  const LogConfig& config = Config();
  if (config.overridden) return config.override_level;
  auto it = config.per_category.find(name_);
  return it == config.per_category.end() ? config.default_level : it->second;
}

void SetGlobalLogLevel(LogLevel level) {
  Config().overridden = true;
  Config().override_level = level;
}

LogMessage::LogMessage(const LogCategory& category, LogLevel level) : category_(category), level_(level) {}

LogMessage::~LogMessage() {
  std::string line = "lightcap[";
  line += category_.name();
  line += "] ";
  line += LevelLetter(level_);
  line += ": ";
  line += stream_.str();
  line += '\n';
  std::lock_guard<std::mutex> lock(OutputMutex());
  ssize_t ignored = ::write(STDERR_FILENO, line.data(), line.size());
  (void)ignored;
}

bool RateLimiter::Allow(uint64_t* suppressed) {
  const int64_t now = MonotonicNs();
  int64_t next = next_allowed_ns_.load(std::memory_order_relaxed);
  if (now >= next && next_allowed_ns_.compare_exchange_strong(next, now + interval_ns_)) {
    *suppressed = suppressed_.exchange(0);
    return true;
  }
  suppressed_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

}  // namespace lightcap
