// t-tests against R 4.x t.test on the `sleep` data (x = extra[1:10],
// y = extra[11:20]); script tests/data/stats/r_reference/all_reference.R,
// values printed with options(digits = 17).
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "persuade/analysis/ttest.hpp"
#include "persuade/core/error.hpp"

namespace {

using namespace persuade::analysis;

const std::vector<double> kSleep1{0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0};
const std::vector<double> kSleep2{1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4};

TEST(PairedTTest, SleepMatchesR) {
  const TTestResult r = paired_t_test(kSleep1, kSleep2);
  EXPECT_NEAR(r.t, -4.06212768338204, 1e-13);
  EXPECT_EQ(r.df, 9);
  EXPECT_NEAR(r.p, 0.0028328901973843, 1e-13);
  EXPECT_NEAR(r.mean_diff, -1.58, 1e-14);  // COL1 − COL2
  EXPECT_NEAR(r.ci_low, -2.45988576327698238, 1e-13);
  EXPECT_NEAR(r.ci_high, -0.70011423672301754, 1e-13);
  EXPECT_NEAR(r.cohen_d, -1.2845575625910546, 1e-13);  // d_z: mean(x−y)/sd(x−y)
  // The values in reference-notes.md (as R prints them by default).
  EXPECT_NEAR(r.t, -4.0621, 5e-5);
  EXPECT_NEAR(r.p, 0.002833, 5e-7);
  EXPECT_NEAR(r.ci_low, -2.4598858, 5e-8);
  EXPECT_NEAR(r.ci_high, -0.7001142, 5e-8);
}

TEST(PairedTTest, OneSidedLessGivesHalfTheTailAndAnOpenInterval) {
  const TTestResult r = paired_t_test(kSleep1, kSleep2, {Alternative::less, 0.95});
  EXPECT_NEAR(r.p, 0.0014164450986921, 1e-13);
  EXPECT_EQ(r.ci_low, -std::numeric_limits<double>::infinity());
  EXPECT_NEAR(r.ci_high, -0.8669947329707165, 1e-13);
}

TEST(StudentTTest, SleepGroupsMatchR) {
  const TTestResult r = student_t_test(kSleep1, kSleep2);
  EXPECT_NEAR(r.t, -1.86081346748685, 1e-13);
  EXPECT_EQ(r.df, 18);
  EXPECT_NEAR(r.p, 0.079186714215938, 1e-13);
  EXPECT_NEAR(r.ci_low, -3.36387403228759840, 1e-13);
  EXPECT_NEAR(r.ci_high, 0.20387403228759859, 1e-13);
  EXPECT_NEAR(r.cohen_d, -0.83218108134953972, 1e-13);
}

TEST(WelchTTest, SleepGroupsMatchR) {
  const TTestResult r = welch_t_test(kSleep1, kSleep2);
  EXPECT_NEAR(r.t, -1.86081346748685, 1e-13);
  EXPECT_NEAR(r.df, 17.7764735161785, 1e-12);
  EXPECT_NEAR(r.p, 0.079394140187358, 1e-13);
  EXPECT_NEAR(r.ci_low, -3.36548323071171041, 1e-13);
  EXPECT_NEAR(r.ci_high, 0.20548323071171018, 1e-13);
  const TTestResult g = welch_t_test(kSleep1, kSleep2, {Alternative::greater, 0.95});
  EXPECT_NEAR(g.p, 0.96030292990632, 1e-13);
  EXPECT_NEAR(g.ci_low, -3.0533814973316065, 1e-13);
  EXPECT_EQ(g.ci_high, std::numeric_limits<double>::infinity());
}

TEST(WelchTTest, UnequalGroupSizesMatchR) {
  const std::vector<double> w{3.1, 2.4, 5.6, 4.4, 3.9, 2.8, 4.1};
  const TTestResult r = welch_t_test(kSleep1, w);
  EXPECT_NEAR(r.t, -4.2959730390163, 1e-12);
  EXPECT_NEAR(r.df, 14.8252286666171, 1e-12);
  EXPECT_NEAR(r.p, 0.00065316145633077, 1e-15);
  EXPECT_NEAR(r.ci_low, -4.5006719456489162, 1e-13);
  EXPECT_NEAR(r.ci_high, -1.5136137686367988, 1e-13);
  EXPECT_NEAR(r.mean_diff, -3.0071428571428571, 1e-14);
  EXPECT_NEAR(r.cohen_d, -1.9426640646209989, 1e-13);  // pooled SD
}

TEST(OneSampleTTest, MatchesR) {
  const TTestResult r = one_sample_t_test(kSleep1, 0.5);
  EXPECT_NEAR(r.t, 0.44190338023794, 1e-13);
  EXPECT_EQ(r.df, 9);
  EXPECT_NEAR(r.p, 0.66898662361467, 1e-13);
  EXPECT_NEAR(r.mean_diff, 0.25, 1e-15);
  // R reports the interval of the mean; ours is of mean − mu.
  EXPECT_NEAR(r.ci_low + 0.5, -0.52978041352623229, 1e-13);
  EXPECT_NEAR(r.ci_high + 0.5, 2.02978041352623251, 1e-13);
  EXPECT_NEAR(r.cohen_d, 0.13974211872793318, 1e-13);
}

TEST(PairedTTest, UnequalLengthsAreRejected) {
  const std::vector<double> shorter{1, 2, 3};
  try {
    paired_t_test(kSleep1, shorter);
    FAIL();
  } catch (const persuade::InputError& e) {
    EXPECT_STREQ(e.what(), "paired t-test: the two samples differ in length (10 and 3)");
  }
}

TEST(PairedTTest, ConstantDifferencesAreRejected) {
  const std::vector<double> a{1, 2, 3}, b{2, 3, 4};
  EXPECT_THROW(paired_t_test(a, b), persuade::InputError);
}

}  // namespace
