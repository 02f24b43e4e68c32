// Repeated-measures and mixed ANOVA against afex 1.2.1 / car 3.1.1 in R
// (tests/data/stats/r_reference/anova_reference.R): afex::aov_ez(...,
// anova_table = list(correction = "none", es = c("ges", "pes"))) for F, p,
// partial and generalised η²; summary(aov_ez(...))$pval.adjustments for GG
// and HF ε (car's HF uses the Lecoutre correction). Constants are %.17g.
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
  double df, df_error, F, p, pes, ges;
  double gg = 1, p_gg = -1, hf = 1, p_hf = -1;  // p_gg/p_hf −1: equal to p
};

void expect_effects(const AnovaResult& r, const std::vector<Expected>& expected) {
  ASSERT_EQ(r.effects.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const AnovaEffect& e = r.effects[i];
    const Expected& x = expected[i];
    SCOPED_TRACE(x.source);
    EXPECT_EQ(e.source, x.source);
    EXPECT_EQ(e.df, x.df);
    EXPECT_EQ(e.df_error, x.df_error);
    EXPECT_NEAR(e.F, x.F, 1e-10 * x.F);
    EXPECT_NEAR(e.p, x.p, 1e-9 * x.p);
    EXPECT_NEAR(e.partial_eta_sq, x.pes, 1e-11);
    EXPECT_NEAR(e.generalized_eta_sq, x.ges, 1e-11);
    if (!e.within) continue;
    EXPECT_NEAR(e.gg_epsilon, x.gg, 1e-11);
    EXPECT_NEAR(e.hf_epsilon, x.hf, 1e-11);
    EXPECT_NEAR(e.p_gg, x.p_gg < 0 ? x.p : x.p_gg, 1e-9 * x.p);
    EXPECT_NEAR(e.p_hf, x.p_hf < 0 ? x.p : x.p_hf, 1e-9 * x.p);
  }
}

TEST(RepeatedMeasuresAnova, TwoWithinFactorsMatchAfexAndPingouin) {
  const AnovaResult r = anova(load_stats_table("pingouin/rm_anova2.csv"),
                              AnovaSpec{"Performance", {}, {"Time", "Metric"}, "Subject"});
  expect_effects(r, {{"Time", 1, 9, 33.852280462899927, 0.00025360766055906837, 0.78997617156473388,
                      0.25401098199463651},
                     {"Metric", 2, 18, 26.95918964382356, 3.8538385756846958e-06,
                      0.74971627311001265, 0.35933497104755197, 0.96910295848997319,
                      5.2324602910235081e-06, 1.2307112729040264, 3.8538385756846958e-06},
                     {"Time:Metric", 2, 18, 12.632270168855511, 0.00037347686147370566,
                      0.58395490026019037, 0.084419980941872572, 0.72716642021412659,
                      0.0017079353298405909, 0.83116099206491012, 0.00095433353424723773}});
  // pingouin's documented values (reference-notes.md, 5 decimals).
  EXPECT_NEAR(r.effects[0].F, 33.85228, 5e-6);
  EXPECT_NEAR(r.effects[1].F, 26.95919, 5e-6);
  EXPECT_NEAR(r.effects[2].F, 12.63227, 5e-6);
  EXPECT_NEAR(r.effects[1].gg_epsilon, 0.96910, 5e-6);
  EXPECT_NEAR(r.effects[2].gg_epsilon, 0.72717, 5e-6);
  EXPECT_EQ(r.subjects, 10u);
}

TEST(RepeatedMeasuresAnova, OneWithinFactorMatchesAfex) {
  // mixed_anova.csv with the between factor ignored.
  expect_effects(anova(load_stats_table("pingouin/mixed_anova.csv"),
                       AnovaSpec{"Scores", {}, {"Time"}, "Subject"}),
                 {{"Time", 2, 118, 3.9127959844668068, 0.022629162231512272, 0.062193961073243001,
                   0.039980716606786357, 0.99875085049667622, 0.022677130836225981,
                   1.033727517006521, 0.022629162231512272}});
}

TEST(MixedAnova, OneBetweenOneWithinMatchesAfex) {
  expect_effects(anova(load_stats_table("pingouin/mixed_anova.csv"),
                       AnovaSpec{"Scores", {"Group"}, {"Time"}, "Subject"}),
                 {{"Group", 1, 58, 5.0517087860919583, 0.028419776007485957, 0.080120093227453865,
                   0.030672732467323667},
                  {"Time", 2, 116, 4.0273941911344258, 0.020369412612829974, 0.064929282354248261,
                   0.042338868495772827, 0.99812027077449372, 0.020437656964750278,
                   1.0336644635195043, 0.020369412612829974},
                  {"Group:Time", 2, 116, 2.7279955868465486, 0.069544807435995504,
                   0.044921548298844594, 0.029075836617928414, 0.99812027077449372,
                   0.069655031018748703, 1.0336644635195043, 0.069544807435995504}});
}

TEST(MixedAnova, UnbalancedGroupsUseTypeIIIAsAfex) {
  // Subjects 0–4 (Control) removed: 25 Control, 30 Meditation.
  const DataTable full = load_stats_table("pingouin/mixed_anova.csv");
  std::vector<double> y;
  Factor subject{"Subject", {}}, time{"Time", {}}, group{"Group", {}};
  for (std::size_t r = 0; r < full.row_count(); ++r) {
    const std::string& s = full.cell(r, *full.find_column("Subject"));
    if (s == "0" || s == "1" || s == "2" || s == "3" || s == "4") continue;
    y.push_back(full.number(r, *full.find_column("Scores")));
    subject.values.push_back(s);
    time.values.push_back(full.cell(r, *full.find_column("Time")));
    group.values.push_back(full.cell(r, *full.find_column("Group")));
  }
  expect_effects(repeated_measures_anova(y, RepeatedMeasuresDesign{subject, {time}, {group}}),
                 {{"Group", 1, 53, 5.0182613910787239, 0.029298022997065031, 0.08649451518811567,
                   0.033240308445914586},
                  {"Time", 2, 106, 3.4576147707697675, 0.03510162380452763, 0.061242664692945988,
                   0.039890397611625855, 0.99749496887317735, 0.035221010598907199,
                   1.0364614820118272, 0.03510162380452763},
                  {"Group:Time", 2, 106, 2.4785352083548653, 0.088714954486315792,
                   0.044675570453446417, 0.028921471858008467, 0.99749496887317735,
                   0.088864373162609644, 1.0364614820118272, 0.088714954486315792}});
}

TEST(RepeatedMeasuresAnova, SeveralObservationsPerCellAreAveragedFirst) {
  // Duplicating every row of rm_anova2 leaves the cell means, hence the
  // whole table, unchanged (afex averages the same way).
  const DataTable t = load_stats_table("pingouin/rm_anova2.csv");
  std::vector<double> y = t.numbers("Performance");
  Factor subject{"Subject", t.texts("Subject")}, time{"Time", t.texts("Time")},
      metric{"Metric", t.texts("Metric")};
  const AnovaResult once = repeated_measures_anova(y, {subject, {time, metric}, {}});
  const std::size_t n = y.size();
  for (std::size_t i = 0; i < n; ++i) {
    y.push_back(y[i]);
    subject.values.push_back(subject.values[i]);
    time.values.push_back(time.values[i]);
    metric.values.push_back(metric.values[i]);
  }
  const AnovaResult twice = repeated_measures_anova(y, {subject, {time, metric}, {}});
  ASSERT_EQ(once.effects.size(), twice.effects.size());
  for (std::size_t i = 0; i < once.effects.size(); ++i) {
    EXPECT_NEAR(once.effects[i].F, twice.effects[i].F, 1e-12 * once.effects[i].F);
  }
  EXPECT_EQ(twice.observations, 2 * n);
}

TEST(RepeatedMeasuresAnova, MissingCellNamesTheSubjectAndCell) {
  const std::vector<double> y{1, 2, 3, 4, 5};
  const RepeatedMeasuresDesign d{
      {"S", {"s1", "s1", "s2", "s2", "s3"}}, {{"T", {"pre", "post", "pre", "post", "pre"}}}, {}};
  try {
    repeated_measures_anova(y, d);
    FAIL();
  } catch (const persuade::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "subject 's3' has no observation for T=post; repeated measures need every "
                 "subject in every within cell");
  }
}

}  // namespace
