// InputError formats one line naming file, line and field.
#include "common/base/error.h"

#include <gtest/gtest.h>

namespace lightcap {
namespace {

TEST(InputError, NamesFileLineAndField) {
  InputError e({"studio.yaml", 14, "cameras[2].model"}, "unknown camera model 'fishy'");
  EXPECT_STREQ(e.what(), "studio.yaml:14: cameras[2].model: unknown camera model 'fishy'");
  EXPECT_EQ(e.where().line, 14);
}

TEST(InputError, LeavesOutWhatIsUnknown) {
  EXPECT_EQ(FormatInputMessage({"a.yaml", 0, ""}, "x"), "a.yaml: x");
  EXPECT_EQ(FormatInputMessage({"", 0, "unit"}, "x"), "unit: x");
  EXPECT_EQ(FormatInputMessage({}, "x"), "x");
}

TEST(InputError, IsAlwaysOneLine) {
  InputError e({"f", 1, "k"}, "first\nsecond\r\nthird");
  EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
}

}  // namespace
}  // namespace lightcap
