#pragma once
// Student t-tests: paired, one-sample, independent (pooled variance) and
// Welch. Conventions (docs/statistics.md):
//   - two-sided by default; `alternative` as R's t.test ("less" means the
//     true mean difference is below zero / below mu);
//   - mean_diff = mean(x1) − mean(x2) (paired: mean of x1 − x2; one-sample:
//     mean(x) − mu); the confidence interval is of mean_diff, one-sided
//     intervals reach ±infinity as in R;
//   - cohen_d: paired = d_z = mean(x1 − x2) / sd(x1 − x2); one-sample =
//     (mean − mu) / sd; independent (Student and Welch) = mean_diff / pooled
//     SD, pooled SD = sqrt(((n1−1)s1² + (n2−1)s2²) / (n1 + n2 − 2)).
// Sums are two-pass and compensated. Pure functions, thread-safe. Bad input
// (too few values, NaN, zero variance) throws persuade::InputError.
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <string_view>

#include "persuade/analysis/table.hpp"

namespace persuade::analysis {

enum class Alternative { two_sided, less, greater };
/// "two-sided" | "less" | "greater"; throws InputError otherwise.
Alternative parse_alternative(std::string_view text);
std::string_view to_string(Alternative alternative);

enum class TTestKind { paired, one_sample, student, welch };
std::string_view to_string(TTestKind kind);  ///< "paired", "one-sample", "student", "welch"

struct TTestOptions {
  Alternative alternative = Alternative::two_sided;
  double confidence = 0.95;  ///< of the interval, in (0, 1)
};

struct TTestResult {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  TTestKind kind = TTestKind::paired;
  Alternative alternative = Alternative::two_sided;
  double confidence = 0.95;
  double t = nan;
  double df = nan;  ///< Welch: Welch–Satterthwaite (non-integer)
  double p = nan;
  double mean_diff = nan;
  double se = nan;  ///< standard error of mean_diff
  double ci_low = nan;
  double ci_high = nan;
  double cohen_d = nan;
  std::size_t n1 = 0;  ///< paired: number of pairs
  std::size_t n2 = 0;  ///< paired: = n1; one-sample: 0
  double mean1 = nan, sd1 = nan;
  double mean2 = nan, sd2 = nan;  ///< one-sample: mean2 = mu, sd2 = NaN
};

/// x1.size() must equal x2.size() (≥ 2 pairs).
TTestResult paired_t_test(std::span<const double> x1, std::span<const double> x2,
                          const TTestOptions& options = {});
TTestResult one_sample_t_test(std::span<const double> x, double mu,
                              const TTestOptions& options = {});
/// Pooled-variance (Student) two-sample test; each group ≥ 1 value, n1+n2 ≥ 3.
TTestResult student_t_test(std::span<const double> x1, std::span<const double> x2,
                           const TTestOptions& options = {});
/// Welch's unequal-variance test; each group ≥ 2 values.
TTestResult welch_t_test(std::span<const double> x1, std::span<const double> x2,
                         const TTestOptions& options = {});

/// A t-test on the columns of a DataTable.
///   paired:     column1, column2 (wide format, one pair per row; rows where
///               both cells are empty are skipped, one empty cell is an error)
///   one_sample: dv, mu
///   student / welch: dv split by the two levels of `groups` (group 1 = the
///               level that appears first in the file)
struct TTestSpec {
  TTestKind kind = TTestKind::paired;
  std::string column1, column2;
  std::string dv, groups;
  double mu = 0;
  TTestOptions options;
};
struct TableTTestResult {
  TTestResult result;
  std::string label1, label2;  ///< column names (paired), group levels, or dv and "mu"
};
/// Errors name the file, line and column (e.g. "data.csv:7:3: column 'b' is
/// empty where 'a' has a value; paired columns need equal lengths").
TableTTestResult t_test(const DataTable& table, const TTestSpec& spec);

}  // namespace persuade::analysis
