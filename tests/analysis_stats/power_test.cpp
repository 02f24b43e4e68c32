// Power and sample size against R's pwr 1.3.0 (tests/data/stats/r_reference/
// ttest_power.R). pwr reports n from uniroot with its default tolerance
// (~1e-4), so the sample sizes are compared with the exact roots of pwr's
// own power formulas, found in R with uniroot(tol = 1e-14); pwr's printed
// n must agree to 1e-6 relative as well.
#include <gtest/gtest.h>

#include "persuade/analysis/power.hpp"
#include "persuade/core/error.hpp"

namespace {

using namespace persuade::analysis;

TEST(TTestPower, MatchesPwrForEveryDesign) {
  EXPECT_NEAR(t_test_power(0.5, 20, TTestDesign::two_sample), 0.33793902892509031, 1e-12);
  EXPECT_NEAR(t_test_power(0.8, 18, TTestDesign::paired), 0.89197380092157574, 1e-12);
  EXPECT_NEAR(t_test_power(0.6, 15, TTestDesign::one_sample, 0.05, Alternative::greater),
              0.71377695342048686, 1e-12);
  EXPECT_NEAR(t_test_power(-0.6, 15, TTestDesign::one_sample, 0.01, Alternative::less),
              0.41078077821972503, 1e-12);
}

TEST(TTestSampleSize, MatchesTheExactRootOfPwrsPowerFunction) {
  const double two = t_test_sample_size(0.5, 0.8, TTestDesign::two_sample);
  EXPECT_NEAR(two, 63.765610190940521, 1e-9);
  EXPECT_NEAR(two, 63.765610444141771, 1e-6 * 63.77);  // pwr.t.test's own n
  const double paired = t_test_sample_size(0.3, 0.9, TTestDesign::paired);
  EXPECT_NEAR(paired, 118.68650521841133, 1e-9);
  EXPECT_NEAR(t_test_power(0.5, two, TTestDesign::two_sample), 0.8, 1e-12);
}

TEST(AnovaPower, MatchesPwrAnovaTest) {
  EXPECT_NEAR(anova_power(3, 20, 0.25), 0.37443107631934985, 1e-9);
  const double n = anova_sample_size(4, 0.25, 0.8);
  EXPECT_NEAR(n, 44.599274284723613, 1e-6);
  EXPECT_NEAR(n, 44.599274299020145, 1e-6);  // pwr.anova.test's own n
  EXPECT_NEAR(anova_power(4, n, 0.25), 0.8, 1e-12);
}

TEST(EffectSize, MinimalDetectableEffectMatchesTheExactRootOfPwr) {
  // Exact roots by uniroot(tol = 1e-14) on pwr's formulas; pwr's own
  // pwr.t.test(n = 18, power = 0.8, type = "paired")$d = 0.70072006517251284
  // and pwr.anova.test(k = 3, n = 20, power = 0.8)$f = 0.4114930944648863.
  const double d = t_test_effect_size(18, 0.8, TTestDesign::paired);
  EXPECT_NEAR(d, 0.70072250079497533, 1e-10);
  EXPECT_NEAR(d, 0.70072006517251284, 1e-5);
  EXPECT_NEAR(t_test_effect_size(20, 0.9, TTestDesign::two_sample, 0.05, Alternative::greater),
              0.9423988047118288, 1e-10);
  EXPECT_NEAR(t_test_effect_size(20, 0.9, TTestDesign::two_sample, 0.05, Alternative::less),
              -0.9423988047118288, 1e-10);
  const double f = anova_effect_size(3, 20, 0.8);
  EXPECT_NEAR(f, 0.41149180457029416, 1e-8);  // noncentral F: R's 1e-9 power accuracy
  EXPECT_NEAR(f, 0.4114930944648863, 1e-5);
}

TEST(F2Power, MatchesPwrF2Test) {
  EXPECT_NEAR(f2_power(2, 50, 0.15), 0.68667683872217, 1e-9);
}

TEST(CohenF, FromEtaSquared) {
  EXPECT_NEAR(cohen_f_from_eta_sq(0.2), 0.5, 1e-15);
}

TEST(TTestSampleSize, ImpossibleRequestsAreRejected) {
  EXPECT_THROW(t_test_sample_size(0, 0.8, TTestDesign::paired), persuade::InputError);
  EXPECT_THROW(t_test_sample_size(0.5, 1.2, TTestDesign::paired), persuade::InputError);
  EXPECT_THROW(t_test_power(0.5, 1, TTestDesign::paired), persuade::InputError);
  try {
    t_test_sample_size(20, 0.8, TTestDesign::two_sample);
    FAIL();
  } catch (const persuade::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "t-test sample size: power 0.800000 is already exceeded at the smallest sample "
                 "size (2.000000)");
  }
}

}  // namespace
