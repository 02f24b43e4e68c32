#include <gtest/gtest.h>

#include <cmath>

#include "persuade/core/text.hpp"

namespace text = persuade::text;

TEST(Text, ParsesWholeNumbersOnly) {
  EXPECT_EQ(text::parse_double(" 1.5 "), 1.5);
  EXPECT_EQ(text::parse_double("+2e3"), 2000.0);
  EXPECT_FALSE(text::parse_double("1.5x").has_value());
  EXPECT_FALSE(text::parse_double("").has_value());
  EXPECT_TRUE(std::isnan(*text::parse_double("nan")));
  EXPECT_EQ(text::parse_int("-42"), -42);
  EXPECT_FALSE(text::parse_int("4.2").has_value());
}

TEST(Text, SplitKeepsEmptyFields) {
  const auto parts = text::split("a,,b,", ',');
  ASSERT_EQ(parts.size(), 4u);
  EXPECT_EQ(parts[1], "");
  EXPECT_EQ(parts[2], "b");
}

TEST(Text, NearestSuggestsCloseWordsOnly) {
  EXPECT_EQ(text::nearest("lamda_plus", {"lambda_plus", "lambda_minus", "camera"}), "lambda_plus");
  EXPECT_EQ(text::nearest("zzzzzz", {"lambda_plus", "camera"}), "");
}
