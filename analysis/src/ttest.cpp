#include "persuade/analysis/ttest.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "persuade/core/error.hpp"
#include "stats_numeric.hpp"

namespace persuade::analysis {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

void require_finite(std::span<const double> x, const char* what) {
  for (double v : x) {
    if (!std::isfinite(v)) throw InputError(std::string(what) + ": values must be finite numbers");
  }
}

void require_confidence(const TTestOptions& options) {
  if (!(options.confidence > 0 && options.confidence < 1)) {
    throw InputError("confidence level must be between 0 and 1, got " +
                     std::to_string(options.confidence));
  }
}

// Fills t, p and the interval from mean_diff, se and df (already set).
void finish(TTestResult& r, const TTestOptions& options) {
  r.alternative = options.alternative;
  r.confidence = options.confidence;
  if (!(r.se > 0)) {
    throw InputError(std::string(to_string(r.kind)) +
                     " t-test: the data have zero variance, t is undefined");
  }
  r.t = r.mean_diff / r.se;
  switch (options.alternative) {
    case Alternative::two_sided: {
      r.p = std::min(1.0, 2.0 * detail::t_upper_tail(std::fabs(r.t), r.df));
      const double q = detail::t_quantile(0.5 + options.confidence / 2.0, r.df);
      r.ci_low = r.mean_diff - q * r.se;
      r.ci_high = r.mean_diff + q * r.se;
      break;
    }
    case Alternative::less: {
      r.p = detail::t_lower_tail(r.t, r.df);
      r.ci_low = -infinity;
      r.ci_high = r.mean_diff + detail::t_quantile(options.confidence, r.df) * r.se;
      break;
    }
    case Alternative::greater: {
      r.p = detail::t_upper_tail(r.t, r.df);
      r.ci_low = r.mean_diff - detail::t_quantile(options.confidence, r.df) * r.se;
      r.ci_high = infinity;
      break;
    }
  }
}

struct GroupSummary {
  double n, mean, var;
};

GroupSummary summarise(std::span<const double> x) {
  return {static_cast<double>(x.size()), detail::mean(x), detail::variance(x)};
}

}  // namespace

Alternative parse_alternative(std::string_view text) {
  if (text == "two-sided" || text == "two.sided") return Alternative::two_sided;
  if (text == "less") return Alternative::less;
  if (text == "greater") return Alternative::greater;
  throw InputError("alternative must be two-sided, less or greater, got '" + std::string(text) +
                   "'");
}

std::string_view to_string(Alternative alternative) {
  switch (alternative) {
    case Alternative::two_sided:
      return "two-sided";
    case Alternative::less:
      return "less";
    case Alternative::greater:
      return "greater";
  }
  return "two-sided";
}

std::string_view to_string(TTestKind kind) {
  switch (kind) {
    case TTestKind::paired:
      return "paired";
    case TTestKind::one_sample:
      return "one-sample";
    case TTestKind::student:
      return "student";
    case TTestKind::welch:
      return "welch";
  }
  return "paired";
}

TTestResult paired_t_test(std::span<const double> x1, std::span<const double> x2,
                          const TTestOptions& options) {
  require_confidence(options);
  if (x1.size() != x2.size()) {
    throw InputError("paired t-test: the two samples differ in length (" +
                     std::to_string(x1.size()) + " and " + std::to_string(x2.size()) + ")");
  }
  if (x1.size() < 2) throw InputError("paired t-test: needs at least 2 pairs");
  require_finite(x1, "paired t-test");
  require_finite(x2, "paired t-test");
  std::vector<double> diff(x1.size());
  for (std::size_t i = 0; i < diff.size(); ++i) diff[i] = x1[i] - x2[i];
  const GroupSummary d = summarise(diff);
  const GroupSummary a = summarise(x1);
  const GroupSummary b = summarise(x2);
  TTestResult r;
  r.kind = TTestKind::paired;
  r.n1 = r.n2 = x1.size();
  r.mean1 = a.mean;
  r.sd1 = std::sqrt(a.var);
  r.mean2 = b.mean;
  r.sd2 = std::sqrt(b.var);
  r.mean_diff = d.mean;
  r.df = d.n - 1;
  r.se = std::sqrt(d.var / d.n);
  finish(r, options);
  r.cohen_d = d.mean / std::sqrt(d.var);  // d_z
  return r;
}

TTestResult one_sample_t_test(std::span<const double> x, double mu, const TTestOptions& options) {
  require_confidence(options);
  if (x.size() < 2) throw InputError("one-sample t-test: needs at least 2 values");
  if (!std::isfinite(mu)) throw InputError("one-sample t-test: mu must be a finite number");
  require_finite(x, "one-sample t-test");
  const GroupSummary a = summarise(x);
  TTestResult r;
  r.kind = TTestKind::one_sample;
  r.n1 = x.size();
  r.mean1 = a.mean;
  r.sd1 = std::sqrt(a.var);
  r.mean2 = mu;
  r.mean_diff = a.mean - mu;
  r.df = a.n - 1;
  r.se = std::sqrt(a.var / a.n);
  finish(r, options);
  r.cohen_d = r.mean_diff / r.sd1;
  return r;
}

namespace {

TTestResult two_sample(std::span<const double> x1, std::span<const double> x2, bool welch,
                       const TTestOptions& options) {
  require_confidence(options);
  const char* name = welch ? "Welch t-test" : "Student t-test";
  if (welch ? (x1.size() < 2 || x2.size() < 2)
            : (x1.empty() || x2.empty() || x1.size() + x2.size() < 3)) {
    throw InputError(std::string(name) + ": not enough observations (" + std::to_string(x1.size()) +
                     " and " + std::to_string(x2.size()) + ")");
  }
  require_finite(x1, name);
  require_finite(x2, name);
  const GroupSummary a = summarise(x1);
  const GroupSummary b = summarise(x2);
  const double ss_a = x1.size() > 1 ? a.var * (a.n - 1) : 0.0;
  const double ss_b = x2.size() > 1 ? b.var * (b.n - 1) : 0.0;
  const double pooled_var = (ss_a + ss_b) / (a.n + b.n - 2);
  TTestResult r;
  r.kind = welch ? TTestKind::welch : TTestKind::student;
  r.n1 = x1.size();
  r.n2 = x2.size();
  r.mean1 = a.mean;
  r.sd1 = std::sqrt(a.var);
  r.mean2 = b.mean;
  r.sd2 = std::sqrt(b.var);
  r.mean_diff = a.mean - b.mean;
  if (welch) {
    const double va = a.var / a.n;
    const double vb = b.var / b.n;
    r.se = std::sqrt(va + vb);
    r.df = (va + vb) * (va + vb) / (va * va / (a.n - 1) + vb * vb / (b.n - 1));
  } else {
    r.se = std::sqrt(pooled_var * (1 / a.n + 1 / b.n));
    r.df = a.n + b.n - 2;
  }
  finish(r, options);
  r.cohen_d = r.mean_diff / std::sqrt(pooled_var);
  return r;
}

}  // namespace

TTestResult student_t_test(std::span<const double> x1, std::span<const double> x2,
                           const TTestOptions& options) {
  return two_sample(x1, x2, false, options);
}

TTestResult welch_t_test(std::span<const double> x1, std::span<const double> x2,
                         const TTestOptions& options) {
  return two_sample(x1, x2, true, options);
}

namespace {

TableTTestResult paired_from_table(const DataTable& table, const TTestSpec& spec) {
  const std::size_t c1 = table.require_column(spec.column1);
  const std::size_t c2 = table.require_column(spec.column2);
  std::vector<double> x1, x2;
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    const bool empty1 = table.cell(r, c1).empty();
    const bool empty2 = table.cell(r, c2).empty();
    if (empty1 && empty2) continue;
    if (empty1 != empty2) {
      const std::size_t empty = empty1 ? c1 : c2;
      const std::size_t full = empty1 ? c2 : c1;
      throw InputError(table.location(r, empty),
                       "column '" + table.column_names()[empty] + "' is empty where '" +
                           table.column_names()[full] +
                           "' has a value; paired columns need equal lengths");
    }
    x1.push_back(table.number(r, c1));
    x2.push_back(table.number(r, c2));
  }
  return {paired_t_test(x1, x2, spec.options), spec.column1, spec.column2};
}

TableTTestResult two_groups_from_table(const DataTable& table, const TTestSpec& spec) {
  const std::size_t g = table.require_column(spec.groups);
  const std::vector<double> y = table.numbers(spec.dv);
  const std::vector<std::string> labels = table.texts(spec.groups);
  std::vector<std::string> levels;
  for (const auto& l : labels) {
    if (std::find(levels.begin(), levels.end(), l) == levels.end()) levels.push_back(l);
  }
  if (levels.size() != 2) {
    std::string list;
    for (const auto& l : levels) list += (list.empty() ? "" : ", ") + l;
    throw InputError(table.header_location(g),
                     "column '" + spec.groups + "' has " + std::to_string(levels.size()) +
                         (levels.size() == 1 ? " group (" : " groups (") + list +
                         "); an independent t-test compares exactly two");
  }
  std::vector<double> x1, x2;
  for (std::size_t r = 0; r < y.size(); ++r) (labels[r] == levels[0] ? x1 : x2).push_back(y[r]);
  const TTestResult result = spec.kind == TTestKind::welch ? welch_t_test(x1, x2, spec.options)
                                                           : student_t_test(x1, x2, spec.options);
  return {result, levels[0], levels[1]};
}

}  // namespace

TableTTestResult t_test(const DataTable& table, const TTestSpec& spec) {
  if (table.row_count() == 0) {
    throw InputError(SourceLocation{table.source_name(), {}, {}}, "no data rows after the header");
  }
  try {
    switch (spec.kind) {
      case TTestKind::paired:
        return paired_from_table(table, spec);
      case TTestKind::one_sample:
        return {one_sample_t_test(table.numbers(spec.dv), spec.mu, spec.options), spec.dv, "mu"};
      case TTestKind::student:
      case TTestKind::welch:
        return two_groups_from_table(table, spec);
    }
  } catch (const Error& e) {
    if (!e.location().file.empty()) throw;
    throw InputError(SourceLocation{table.source_name(), {}, {}}, e.message());
  }
  throw InputError("unknown t-test kind");
}

}  // namespace persuade::analysis
