#include <gtest/gtest.h>

#include "persuade/core/error.hpp"

using namespace persuade;

TEST(Error, MessageCarriesFileLineAndColumn) {
  const InputError e(SourceLocation{"gaze.tsv", 12, 3}, "not a number 'abc'");
  EXPECT_STREQ(e.what(), "gaze.tsv:12:3: not a number 'abc'");
  EXPECT_EQ(e.message(), "not a number 'abc'");
  EXPECT_EQ(e.status(), ExitStatus::bad_input);
  EXPECT_STREQ(InputError(SourceLocation{"a.csv", 4, {}}, "x").what(), "a.csv:4: x");
  EXPECT_STREQ(InputError(SourceLocation{"a.csv", {}, {}}, "x").what(), "a.csv: x");
  EXPECT_STREQ(RunError("disk full").what(), "disk full");
  EXPECT_EQ(RunError("disk full").status(), ExitStatus::failure);
}
