#pragma once
// Analysis of variance: one-way, between-subjects factorial (Type I, II, III
// sums of squares, unbalanced designs), repeated measures (any number of
// within factors, with Greenhouse–Geisser and Huynh–Feldt ε) and mixed
// designs (within + between factors). Conventions (docs/statistics.md):
//   - Type III uses sum-to-zero contrasts, as R with options(contrasts =
//     c("contr.sum", "contr.poly")) and car::Anova(type = 3); Type I is
//     sequential in the order the factors are given (R's aov / anova);
//     Type II is car::Anova(type = 2).
//   - Effects are named as R names them: "A", "B", "A:B".
//   - Repeated measures follow the multivariate (car / afex) formulation:
//     every subject needs every within cell; several observations of one
//     subject in one cell are averaged first (as afex does). The
//     between-subjects part of repeated-measures and mixed designs uses
//     Type III (afex's default).
//   - Generalised η² is Olejnik & Algina (2003) with every factor
//     manipulated (as afex "ges"); for purely between designs it equals
//     partial η².
//   - Huynh–Feldt ε uses the Lecoutre (1991) correction, as car and afex;
//     reported uncapped, the p-value uses min(1, ε).
// Numerics: the response is centred on its two-pass mean; one-way sums use
// compensated (Neumaier) summation about group means; factorial models are
// solved by Householder QR (no normal equations).
// All functions are pure and thread-safe. Errors throw persuade::InputError
// (message without a file location; the DataTable entry point adds one).
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "persuade/analysis/table.hpp"

namespace persuade::analysis {

enum class SsType : int { type1 = 1, type2 = 2, type3 = 3 };

/// A categorical factor: its name and one level label per observation.
struct Factor {
  std::string name;
  std::vector<std::string> values;
};

struct AnovaEffect {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::string source;  ///< "A", "A:B", ...
  double df = nan;
  double df_error = nan;
  double ss = nan;
  double ss_error = nan;
  double ms = nan;
  double ms_error = nan;
  double F = nan;
  double p = nan;
  double partial_eta_sq = nan;      ///< ss / (ss + ss_error)
  double generalized_eta_sq = nan;  ///< Olejnik & Algina, all factors manipulated
  /// Within-subject effects only (NaN otherwise). ε are the sphericity
  /// corrections; p_gg / p_hf the p-values with df and df_error times ε
  /// (p_hf uses min(1, hf_epsilon)). For effects with df = 1, ε = 1.
  bool within = false;
  double gg_epsilon = nan;
  double hf_epsilon = nan;
  double p_gg = nan;
  double p_hf = nan;
};

struct AnovaResult {
  std::vector<AnovaEffect> effects;  ///< in R's order: main effects, then interactions
  SsType ss_type = SsType::type3;
  std::size_t observations = 0;  ///< rows used (before any per-cell averaging)
  std::size_t subjects = 0;      ///< repeated measures only; 0 otherwise
  /// Between-subjects designs: the residual line (df, ss, ms).
  double df_residual = AnovaEffect::nan;
  double ss_residual = AnovaEffect::nan;
};

/// One-way ANOVA of `y` by `group` (y.size() == group.values.size()).
/// Needs ≥ 2 levels and at least one residual degree of freedom.
AnovaResult one_way_anova(std::span<const double> y, const Factor& group);

/// Between-subjects factorial ANOVA with all interactions of `factors`
/// (1 to 4 factors). Type II and III need every cell of the design to hold
/// at least one observation; Type I accepts empty cells only when the
/// model stays estimable (otherwise it throws too).
AnovaResult factorial_anova(std::span<const double> y, std::span<const Factor> factors,
                            SsType ss_type = SsType::type3);

/// Repeated-measures / mixed ANOVA. `subject` labels each observation;
/// `within` factors vary inside subjects (≥ 1), `between` factors must be
/// constant within each subject (may be empty). Every subject must have at
/// least one observation in every within cell.
struct RepeatedMeasuresDesign {
  Factor subject;
  std::vector<Factor> within;
  std::vector<Factor> between;
};
AnovaResult repeated_measures_anova(std::span<const double> y,
                                    const RepeatedMeasuresDesign& design);

/// What to analyse in a DataTable (column names).
struct AnovaSpec {
  std::string dv;
  std::vector<std::string> between;
  std::vector<std::string> within;
  std::string subject;  ///< required when `within` is non-empty
  SsType ss_type = SsType::type3;
};
/// Reads the columns of `spec` from `table` and runs factorial_anova (no
/// within factors) or repeated_measures_anova. Errors carry the table's file
/// name with the line and column of the offending cell, or line 1 and the
/// factor's column for design problems (one level, empty cells).
AnovaResult anova(const DataTable& table, const AnovaSpec& spec);

}  // namespace persuade::analysis
