// Logging facade: level parsing, thresholds, rate limiting.
#include "common/base/log.h"

#include <gtest/gtest.h>

#include <thread>

namespace lightcap {
namespace {

TEST(Log, ParsesLevels) {
  LogLevel level;
  ASSERT_TRUE(ParseLogLevel("debug", &level));
  EXPECT_EQ(level, LogLevel::kDebug);
  ASSERT_TRUE(ParseLogLevel("warn", &level));
  EXPECT_EQ(level, LogLevel::kWarning);
  EXPECT_FALSE(ParseLogLevel("loud", &level));
}

TEST(Log, GlobalLevelOverridesThreshold) {
  LogCategory category("test");
  SetGlobalLogLevel(LogLevel::kError);
  EXPECT_FALSE(category.Enabled(LogLevel::kWarning));
  EXPECT_TRUE(category.Enabled(LogLevel::kError));
  int evaluated = 0;
  LC_LOG(category, Info) << ++evaluated;  // disabled: the stream expression is not evaluated
  EXPECT_EQ(evaluated, 0);
  SetGlobalLogLevel(LogLevel::kInfo);
  EXPECT_TRUE(category.Enabled(LogLevel::kInfo));
}

TEST(Log, RateLimiterAllowsOnePerIntervalAndCountsTheRest) {
  RateLimiter limiter(std::chrono::milliseconds(200));
  uint64_t suppressed = 99;
  ASSERT_TRUE(limiter.Allow(&suppressed));
  EXPECT_EQ(suppressed, 0u);
  int allowed = 0;
  for (int i = 0; i < 1000; ++i) allowed += limiter.Allow(&suppressed) ? 1 : 0;
  // 1000 calls take far less than 200 ms; allowing one more would need a stall that long.
  EXPECT_LE(allowed, 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(220));
  ASSERT_TRUE(limiter.Allow(&suppressed));
  EXPECT_GE(suppressed, 999u - static_cast<uint64_t>(allowed));
}

}  // namespace
}  // namespace lightcap
