// `persuade stats ...` as a user runs it: JSON contract, reference values
// through the whole CLI, and the exact one-line messages for bad input.
#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace {

using persuade::testing::CommandResult;
using persuade::testing::run_persuade;
using persuade::testing::TempDir;
using persuade::testing::write_text;

std::string data(const std::string& relative) {
  return (persuade::testing::test_data_dir() / "stats" / relative).string();
}

const char* kSleepWide =
    "before,after\n0.7,1.9\n-1.6,0.8\n-0.2,1.1\n-1.2,0.1\n-0.1,-0.1\n3.4,4.4\n3.7,5.5\n"
    "0.8,1.6\n0.0,4.6\n2.0,3.4\n";

// Runs a command expected to fail on bad input: exit 2, nothing on stdout,
// exactly one line on stderr.
void expect_bad_input(const std::vector<std::string>& args, const std::string& message) {
  const CommandResult r = run_persuade(args);
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "persuade: " + message + "\n");
}

TEST(StatsCli, AnovaJsonCarriesTheTypeIITableAtFullPrecision) {
  const CommandResult r =
      run_persuade({"stats", "anova", data("pingouin/anova2_unbalanced.csv"), "--dv", "Scores",
                    "--between", "Diet,Exercise", "--ss-type", "2", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["effects"].size(), 3u);
  // car::Anova(type = 2), see anova_test.cpp.
  EXPECT_EQ(j["effects"][0]["source"], "Diet");
  EXPECT_NEAR(j["effects"][0]["F"].get<double>(), 7.4228028503562991, 1e-12);
  EXPECT_NEAR(j["effects"][0]["p"].get<double>(), 0.034437249453212325, 1e-12);
  EXPECT_EQ(j["effects"][0]["df"].get<double>(), 1);
  EXPECT_EQ(j["effects"][0]["df_error"].get<double>(), 6);
  EXPECT_NEAR(j["effects"][1]["ss"].get<double>(), 180.62500000000011, 1e-10);
  EXPECT_NEAR(j["effects"][2]["ms"].get<double>(), 15.625, 1e-10);
  EXPECT_NEAR(j["effects"][2]["partial_eta_sq"].get<double>(), 15.625 / (15.625 + 315.75), 1e-14);
  EXPECT_EQ(j["ss_type"], 2);
}

TEST(StatsCli, RepeatedMeasuresJsonHasSphericityCorrections) {
  const CommandResult r =
      run_persuade({"stats", "anova", data("pingouin/rm_anova2.csv"), "--dv", "Performance",
                    "--within", "Time,Metric", "--subject", "Subject", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["effects"].size(), 3u);
  EXPECT_EQ(j["effects"][2]["source"], "Time:Metric");
  EXPECT_NEAR(j["effects"][2]["gg_epsilon"].get<double>(), 0.72716642021412659, 1e-12);
  EXPECT_NEAR(j["effects"][2]["hf_epsilon"].get<double>(), 0.83116099206491012, 1e-12);
  EXPECT_NEAR(j["effects"][2]["p_gg"].get<double>(), 0.0017079353298405909, 1e-13);
  EXPECT_EQ(j["design"], "repeated");
  EXPECT_EQ(j["subjects"], 10);
}

TEST(StatsCli, AnovaTableIsHumanReadable) {
  const CommandResult r = run_persuade({"stats", "anova", data("pingouin/anova2_unbalanced.csv"),
                                        "--dv", "Scores", "--between", "Diet,Exercise"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.out.find("Type 3 sums of squares, 10 observations"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Diet:Exercise"), std::string::npos);
  EXPECT_NE(r.out.find("Residuals"), std::string::npos);
}

TEST(StatsCli, PairedTTestJsonMatchesRsSleepTest) {
  TempDir dir;
  write_text(dir / "sleep.csv", kSleepWide);
  const CommandResult r = run_persuade(
      {"stats", "ttest", (dir / "sleep.csv").string(), "--paired", "before,after", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["t"].get<double>(), -4.06212768338204, 1e-13);
  EXPECT_EQ(j["df"].get<double>(), 9);
  EXPECT_NEAR(j["p"].get<double>(), 0.0028328901973843, 1e-13);
  EXPECT_NEAR(j["mean_diff"].get<double>(), -1.58, 1e-14);
  EXPECT_NEAR(j["ci95"][0].get<double>(), -2.45988576327698238, 1e-13);
  EXPECT_NEAR(j["ci95"][1].get<double>(), -0.70011423672301754, 1e-13);
  EXPECT_NEAR(j["cohen_d"].get<double>(), -1.2845575625910546, 1e-13);
}

TEST(StatsCli, WelchTTestOnGroupsInLongFormat) {
  TempDir dir;
  std::string csv = "g,y\n";
  const double x[] = {0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0};
  const double w[] = {1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4};
  for (double v : x) csv += "drug1," + std::to_string(v) + "\n";
  for (double v : w) csv += "drug2," + std::to_string(v) + "\n";
  write_text(dir / "long.csv", csv);
  const CommandResult r = run_persuade({"stats", "ttest", (dir / "long.csv").string(), "--groups",
                                        "g", "--dv", "y", "--welch", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["df"].get<double>(), 17.7764735161785, 1e-12);  // R t.test (Welch)
  EXPECT_NEAR(j["p"].get<double>(), 0.079394140187358, 1e-13);
  EXPECT_EQ(j["label1"], "drug1");
}

TEST(StatsCli, PowerAndSampleSizeMatchPwr) {
  CommandResult r = run_persuade(
      {"stats", "power", "ttest", "--d", "0.8", "--n", "18", "--design", "paired", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["power"].get<double>(), 0.89197380092157574, 1e-12);
  r = run_persuade(
      {"stats", "power", "anova", "--groups", "4", "--f", "0.25", "--power", "0.8", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["n"].get<double>(), 44.599274299020145, 1e-6);
  EXPECT_EQ(j["n_rounded_up"].get<double>(), 45);
  r = run_persuade(
      {"stats", "power", "ttest", "--n", "18", "--power", "0.8", "--design", "paired", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["d"].get<double>(), 0.70072250079497533, 1e-10);
}

TEST(StatsCli, AdjustMatchesPAdjust) {
  const CommandResult r = run_persuade(
      {"stats", "adjust", "0.01", "0.04", "0.03", "0.005", "--method", "holm", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // R: p.adjust(c(0.01, 0.04, 0.03, 0.005), "holm") = 0.03 0.06 0.06 0.02
  EXPECT_NEAR(j["adjusted"][0].get<double>(), 0.03, 1e-15);
  EXPECT_NEAR(j["adjusted"][1].get<double>(), 0.06, 1e-15);
  EXPECT_NEAR(j["adjusted"][2].get<double>(), 0.06, 1e-15);
  EXPECT_NEAR(j["adjusted"][3].get<double>(), 0.02, 1e-15);
}

class StatsCliBadInput : public ::testing::Test {
 protected:
  std::string file(const std::string& name, const std::string& contents) {
    const auto path = dir_ / name;
    write_text(path, contents);
    return path.string();
  }
  TempDir dir_;
};

TEST_F(StatsCliBadInput, MissingFile) {
  const std::string path = (dir_ / "nope.csv").string();
  expect_bad_input({"stats", "anova", path, "--dv", "y", "--between", "g"},
                   path + ": cannot read file");
}

TEST_F(StatsCliBadInput, EmptyFile) {
  const std::string path = file("empty.csv", "");
  expect_bad_input({"stats", "anova", path, "--dv", "y", "--between", "g"},
                   path + ": empty file (expected a header line)");
}

TEST_F(StatsCliBadInput, HeaderOnly) {
  const std::string path = file("header.csv", "g,y\n");
  expect_bad_input({"stats", "anova", path, "--dv", "y", "--between", "g"},
                   path + ": no data rows after the header");
}

TEST_F(StatsCliBadInput, MalformedRow) {
  const std::string path = file("bad.csv", "g,y\na,1\nb\n");
  expect_bad_input({"stats", "anova", path, "--dv", "y", "--between", "g"},
                   path + ":3: expected 2 fields as in the header, found 1");
}

TEST_F(StatsCliBadInput, MissingColumnSuggestsTheNearestName) {
  const std::string path = file("d.csv", "group,score\na,1\nb,2\n");
  expect_bad_input({"stats", "anova", path, "--dv", "scroe", "--between", "group"},
                   path + ":1: no column 'scroe' (did you mean 'score'?)");
}

TEST_F(StatsCliBadInput, NonNumericCell) {
  const std::string path = file("d.csv", "g,y\na,1\na,2\nb,x3\nb,4\n");
  expect_bad_input({"stats", "anova", path, "--dv", "y", "--between", "g"},
                   path + ":4:2: column 'y': expected a number, got 'x3'");
}

TEST_F(StatsCliBadInput, FactorWithOneLevel) {
  const std::string path = file("d.csv", "y,g\n1,a\n2,a\n3,a\n");
  expect_bad_input(
      {"stats", "anova", path, "--dv", "y", "--between", "g"},
      path + ":1:2: factor 'g' has only one level ('a'); an ANOVA factor needs at least two");
}

TEST_F(StatsCliBadInput, EmptyCellForTypeIII) {
  const std::string path = file("d.csv", "A,B,y\na1,b1,1\na1,b2,2\na2,b1,3\na2,b1,4\na1,b1,5\n");
  expect_bad_input({"stats", "anova", path, "--dv", "y", "--between", "A,B"},
                   path +
                       ":1:1: no observations for A=a2, B=b2; Type 3 sums of squares need every "
                       "cell of the design");
}

TEST_F(StatsCliBadInput, SubjectMissingAWithinCell) {
  const std::string path =
      file("d.csv", "S,T,y\ns1,pre,1\ns1,post,2\ns2,pre,3\ns2,post,5\ns3,pre,4\n");
  expect_bad_input({"stats", "anova", path, "--dv", "y", "--within", "T", "--subject", "S"},
                   path +
                       ":6:1: subject 's3' has no observation for T=post; repeated measures need "
                       "every subject in every within cell");
}

TEST_F(StatsCliBadInput, UnequalPairedLengths) {
  const std::string path = file("d.csv", "before,after\n1,2\n2,4\n3,\n");
  expect_bad_input({"stats", "ttest", path, "--paired", "before,after"},
                   path +
                       ":4:2: column 'after' is empty where 'before' has a value; paired "
                       "columns need equal lengths");
}

TEST_F(StatsCliBadInput, TTestGroupsNeedExactlyTwoLevels) {
  const std::string path = file("d.csv", "g,y\na,1\nb,2\nc,3\n");
  expect_bad_input({"stats", "ttest", path, "--groups", "g", "--dv", "y"},
                   path +
                       ":1:1: column 'g' has 3 groups (a, b, c); an independent t-test "
                       "compares exactly two");
}

TEST_F(StatsCliBadInput, ImpossibleOptions) {
  const std::string path = file("d.csv", "g,y\na,1\nb,2\na,3\nb,5\n");
  expect_bad_input({"stats", "anova", path, "--dv", "y", "--between", "g", "--ss-type", "4"},
                   "--ss-type must be 1, 2 or 3, got 4");
  expect_bad_input({"stats", "ttest", path, "--dv", "y"},
                   "give exactly one of --paired COL1,COL2, --groups COL --dv COL or "
                   "--one-sample MU --dv COL");
  expect_bad_input({"stats", "power", "ttest", "--d", "0.5", "--n", "10", "--power", "0.8"},
                   "give exactly two of --d, --n and --power (the third is computed)");
  expect_bad_input({"stats", "power", "anova", "--groups", "1", "--f", "0.25", "--n", "10"},
                   "a one-way ANOVA needs at least 2 groups, got 1");
}

}  // namespace
