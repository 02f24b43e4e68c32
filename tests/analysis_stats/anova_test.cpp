// Between-subjects ANOVA against R 4.x (car 3.1.1). Reference values were
// produced with tests/data/stats/r_reference/anova_reference.R (run from
// tests/data/stats: Rscript r_reference/anova_reference.R; output in anova_reference.out); each
// constant is R's value printed with %.17g. Types: anova(lm) = Type I, car::Anova(type=2),
// car::Anova(type=3) with options(contrasts = c("contr.sum", "contr.poly")).
// statsmodels 0.13.5 anova_lm (typ 1/2/3, Sum contrasts) agrees with R to
// ~1e-13 relative (r_reference/statsmodels_check.py and .out).
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "persuade/analysis/anova.hpp"
#include "persuade/analysis/table.hpp"
#include "stats_test_data.hpp"

namespace {

using namespace persuade::analysis;

using persuade::testing::load_stats_table;

struct Expected {
  const char* source;
  double df, ss, F, p;
};

void expect_effects(const AnovaResult& r, const std::vector<Expected>& expected, double df_error,
                    double ss_error) {
  ASSERT_EQ(r.effects.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const AnovaEffect& e = r.effects[i];
    const Expected& x = expected[i];
    SCOPED_TRACE(x.source);
    EXPECT_EQ(e.source, x.source);
    EXPECT_EQ(e.df, x.df);
    EXPECT_EQ(e.df_error, df_error);
    // R's own results carry ~1e-13 relative rounding; 1e-10 is far below
    // any difference between sums-of-squares types.
    EXPECT_NEAR(e.ss, x.ss, 1e-10 * x.ss);
    EXPECT_NEAR(e.ss_error, ss_error, 1e-10 * ss_error);
    EXPECT_NEAR(e.F, x.F, 1e-10 * x.F);
    EXPECT_NEAR(e.p, x.p, 1e-9 * x.p);
    EXPECT_NEAR(e.partial_eta_sq, x.ss / (x.ss + ss_error), 1e-12);
    EXPECT_DOUBLE_EQ(e.generalized_eta_sq, e.partial_eta_sq);
  }
}

AnovaResult run(const DataTable& t, const std::string& dv, std::vector<std::string> between,
                SsType type) {
  return anova(t, AnovaSpec{dv, std::move(between), {}, "", type});
}

const double kU232ResidualSs = 30.870501049999977;

TEST(FactorialAnova, ThreeWayUnbalancedTypeIMatchesR) {
  expect_effects(run(load_stats_table("unbalanced_2x3x2.csv"), "y", {"A", "B", "C"}, SsType::type1),
                 {{"A", 1, 32.546551142857098, 31.628788036328739, 4.0049079517094216e-06},
                  {"B", 2, 19.612200954293982, 9.5295833986604492, 0.00062519615763459598},
                  {"C", 1, 1.6590607662745125, 1.6122777828458801, 0.21393325818037559},
                  {"A:B", 2, 15.489522131577536, 7.5263706150199727, 0.0022438845581539521},
                  {"A:C", 1, 0.87678084921154797, 0.85205696641410555, 0.36333603853559515},
                  {"B:C", 2, 2.6731064075058777, 1.2988644417414856, 0.28774558577245873},
                  {"A:B:C", 2, 0.8748051744698343, 0.42506850134353508, 0.6576008490286489}},
                 30, kU232ResidualSs);
}

TEST(FactorialAnova, ThreeWayUnbalancedTypeIIMatchesCar) {
  expect_effects(run(load_stats_table("unbalanced_2x3x2.csv"), "y", {"A", "B", "C"}, SsType::type2),
                 {{"A", 1, 28.059557934606683, 27.268321193581702, 1.2448134331195783e-05},
                  {"B", 2, 20.083724753807996, 9.7586971723972127, 0.00054381610727210312},
                  {"C", 1, 1.2631790410349915, 1.2275593185116047, 0.27668641759654},
                  {"A:B", 2, 16.494717040705137, 8.0147955878603163, 0.0016265299205827548},
                  {"A:C", 1, 0.53771694004005965, 0.52255414238577136, 0.47535254445448549},
                  {"B:C", 2, 2.6731064075058804, 1.298864441741487, 0.28774558577245812},
                  {"A:B:C", 2, 0.87480517446983441, 0.42506850134353513, 0.65760084902864868}},
                 30, kU232ResidualSs);
}

TEST(FactorialAnova, ThreeWayUnbalancedTypeIIIMatchesCarWithContrSum) {
  expect_effects(run(load_stats_table("unbalanced_2x3x2.csv"), "y", {"A", "B", "C"}, SsType::type3),
                 {{"A", 1, 22.304906787950923, 21.675942433027931, 6.1479372854342221e-05},
                  {"B", 2, 13.563602962868142, 6.5905650223653334, 0.0042404189544259915},
                  {"C", 1, 0.48590650974026772, 0.47220468720600967, 0.49725291985630615},
                  {"A:B", 2, 17.282632792679745, 8.3976444525572873, 0.0012699506003794026},
                  {"A:C", 1, 0.80922575937951535, 0.7864068270892377, 0.38224298212980834},
                  {"B:C", 2, 2.7383870320735291, 1.3305843469975998, 0.27947502864141649},
                  {"A:B:C", 2, 0.87480517446983441, 0.42506850134353513, 0.65760084902864868}},
                 30, kU232ResidualSs);
}

TEST(FactorialAnova, TypeIIsSequentialInTheGivenFactorOrder) {
  // R: anova(lm(y ~ B * A)) on the same data (anova_reference.R).
  expect_effects(run(load_stats_table("unbalanced_2x3x2.csv"), "y", {"B", "A"}, SsType::type1),
                 {{"B", 2, 22.669887924624341, 11.16182024774756, 0.00016913822785510999},
                  {"A", 1, 29.488864172526739, 29.038467441778572, 4.5607635069450296e-06},
                  {"B:A", 2, 15.885403856817051, 7.8213894573369807, 0.0015110267273993759}},
                 36, 36.558372522222221);
}

TEST(FactorialAnova, PingouinUnbalancedTypeIIMatchesPingouinAndCar) {
  // pingouin's documented values F 7.423, 3.432, 0.297 (reference-notes.md)
  // agree with car::Anova(type = 2) to all printed digits.
  const AnovaResult r = run(load_stats_table("pingouin/anova2_unbalanced.csv"), "Scores",
                            {"Diet", "Exercise"}, SsType::type2);
  expect_effects(r,
                 {{"Diet", 1, 390.62500000000023, 7.4228028503562991, 0.034437249453212325},
                  {"Exercise", 1, 180.62500000000011, 3.4323040380047529, 0.11337327530300655},
                  {"Diet:Exercise", 1, 15.625, 0.29691211401425177, 0.60547033260072247}},
                 6, 315.75);
  EXPECT_NEAR(r.effects[0].F, 7.423, 5e-4);
  EXPECT_NEAR(r.effects[1].F, 3.432, 5e-4);
  EXPECT_NEAR(r.effects[2].F, 0.297, 5e-4);
}

TEST(FactorialAnova, PingouinUnbalancedTypeIAndIIIMatchR) {
  const DataTable t = load_stats_table("pingouin/anova2_unbalanced.csv");
  expect_effects(
      run(t, "Scores", {"Diet", "Exercise"}, SsType::type1),
      {{"Diet", 1, 1210.0000000000011, 22.992874109263681, 0.003015861031197479},
       {"Exercise", 1, 180.62500000000006, 3.4323040380047516, 0.11337327530300655},
       {"Diet:Exercise", 1, 15.624999999999989, 0.2969121140142516, 0.60547033260072269}},
      6, 315.75);
  expect_effects(run(t, "Scores", {"Diet", "Exercise"}, SsType::type3),
                 {{"Diet", 1, 390.62500000000023, 7.4228028503562991, 0.034437249453212325},
                  {"Exercise", 1, 180.62500000000011, 3.4323040380047529, 0.11337327530300655},
                  {"Diet:Exercise", 1, 15.625, 0.29691211401425177, 0.60547033260072247}},
                 6, 315.75);
}

TEST(FactorialAnova, BalancedDesignGivesTheSameTableForEveryType) {
  const DataTable t = load_stats_table("pingouin/anova2.csv");
  const std::vector<Expected> expected{
      {"Blend", 1, 2.0416666666660603, 0.0037679747776371043, 0.95172997920176172},
      {"Crop", 2, 2736.5833333333285, 2.5252351780175797, 0.10797778632812988},
      {"Blend:Crop", 2, 2360.0833333333303, 2.1778125240304487, 0.14222344475609436}};
  for (SsType type : {SsType::type1, SsType::type2, SsType::type3}) {
    // Blend's SS is tiny next to the data (2.04 vs 508377 for the mean),
    // so its last digits in R's output are rounding: 1e-10 still holds.
    expect_effects(run(t, "Yield", {"Blend", "Crop"}, type), expected, 18, 9753.25);
  }
}

TEST(FactorialAnova, OneWayAgreesWithTheLeastSquaresModel) {
  const DataTable t = load_stats_table("unbalanced_2x3x2.csv");
  const Factor b{"B", t.texts("B")};
  const AnovaResult direct = one_way_anova(t.numbers("y"), b);
  // R: anova(lm(y ~ B)) → SS 22.669887924624319, residual 81.932640551566024.
  ASSERT_EQ(direct.effects.size(), 1u);
  EXPECT_NEAR(direct.effects[0].ss, 22.669887924624319, 1e-12 * 22.67);
  EXPECT_NEAR(direct.effects[0].ss_error, 81.932640551566024, 1e-12 * 81.93);
  EXPECT_NEAR(direct.effects[0].F, 5.39544, 5e-6);
  const AnovaResult model = run(t, "y", {"B"}, SsType::type3);
  EXPECT_NEAR(model.effects[0].F, direct.effects[0].F, 1e-12 * direct.effects[0].F);
}

TEST(FactorialAnova, EmptyCellIsRejectedForTypeIIAndIII) {
  const std::vector<double> y{1, 2, 3, 4, 5, 6};
  const std::vector<Factor> f{{"A", {"a", "a", "b", "b", "b", "a"}},
                              {"B", {"x", "y", "x", "x", "x", "y"}}};
  try {
    factorial_anova(y, f, SsType::type3);
    FAIL();
  } catch (const persuade::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "no observations for A=b, B=y; Type 3 sums of squares need every cell of the "
                 "design");
  }
  EXPECT_THROW(factorial_anova(y, f, SsType::type2), persuade::InputError);
}

TEST(FactorialAnova, TypeIWithAnEmptyCellDropsTheAliasedInteraction) {
  // Same design: A:B is not estimable (df 0) and is left out, as R's anova.
  // R: d <- data.frame(y = c(1, 2, 3, 4, 5, 6.5), A = c("a","a","b","b","b","a"),
  //    B = c("x","y","x","x","x","y")); anova(lm(y ~ A * B, d))
  const std::vector<double> y{1, 2, 3, 4, 5, 6.5};
  const std::vector<Factor> f{{"A", {"a", "a", "b", "b", "b", "a"}},
                              {"B", {"x", "y", "x", "x", "x", "y"}}};
  const AnovaResult r = factorial_anova(y, f, SsType::type1);
  expect_effects(r,
                 {{"A", 1, 1.0416666666666659, 0.2577319587628864, 0.64665321689659838},
                  {"B", 1, 7.041666666666659, 1.7422680412371114, 0.27853294910799348}},
                 3, 12.125000000000002);
}

TEST(FactorialAnova, FactorWithOneLevelIsRejected) {
  const std::vector<double> y{1, 2, 3};
  const std::vector<Factor> f{{"A", {"a", "a", "a"}}};
  try {
    factorial_anova(y, f);
    FAIL();
  } catch (const persuade::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "factor 'A' has only one level ('a'); an ANOVA factor needs at least two");
  }
}

}  // namespace
