#include <gtest/gtest.h>

#include "test_support.hpp"

using persuade::testing::run_persuade;

TEST(Cli, HelpListsCommandsAndExitsZero) {
  const auto r = run_persuade({"--help"});
  EXPECT_EQ(r.exit_status, 0);
  EXPECT_NE(r.out.find("version"), std::string::npos);
}

TEST(Cli, UnknownCommandIsBadInputWithStatus2) {
  const auto r = run_persuade({"no-such-command"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err.rfind("persuade: ", 0), 0u) << r.err;
}

TEST(Cli, NoCommandIsAnError) {
  const auto r = run_persuade({});
  EXPECT_EQ(r.exit_status, 2);
}
