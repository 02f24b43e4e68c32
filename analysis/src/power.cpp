#include "persuade/analysis/power.hpp"

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/non_central_f.hpp>
#include <boost/math/distributions/non_central_t.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/tools/roots.hpp>

#include "persuade/core/error.hpp"

namespace persuade::analysis {
namespace {

namespace bm = boost::math;

void require_alpha(double alpha) {
  if (!(alpha > 0 && alpha < 1)) {
    throw InputError("significance level must be between 0 and 1, got " + std::to_string(alpha));
  }
}

void require_power(double power) {
  if (!(power > 0 && power < 1)) {
    throw InputError("power must be between 0 and 1, got " + std::to_string(power));
  }
}

double samples_per_unit(TTestDesign design) {
  return design == TTestDesign::two_sample ? 2.0 : 1.0;
}

// Solves power(n) = target for n in [low, ∞), power increasing in n: the
// bracket grows geometrically, then TOMS 748 narrows it to ~1e-15 relative.
double solve_for_n(const std::function<double(double)>& power, double target, double low,
                   const char* what) {
  const double at_low = power(low);
  if (at_low >= target) {
    throw InputError(std::string(what) + ": power " + std::to_string(target) +
                     " is already exceeded at the smallest sample size (" + std::to_string(low) +
                     ")");
  }
  double high = low * 2;
  double at_high = power(high);
  while (at_high < target) {
    low = high;
    high *= 2;
    if (high > 1e9) {
      throw InputError(std::string(what) + ": power " + std::to_string(target) +
                       " is not reached with any sample size up to 1e9");
    }
    at_high = power(high);
  }
  std::uintmax_t iterations = 200;
  const auto f = [&](double n) { return power(n) - target; };
  const auto bracket = bm::tools::toms748_solve(f, low, high, power(low) - target, at_high - target,
                                                bm::tools::eps_tolerance<double>(50), iterations);
  return 0.5 * (bracket.first + bracket.second);
}

// Solves power(x) = target for x in [low, high], power increasing in x.
double solve_in_bracket(const std::function<double(double)>& power, double target, double low,
                        double high, const char* what) {
  const double at_low = power(low) - target;
  const double at_high = power(high) - target;
  if (at_low >= 0 || at_high <= 0) {
    throw InputError(std::string(what) + ": power " + std::to_string(target) +
                     " is not reachable with any effect size in [" + std::to_string(low) + ", " +
                     std::to_string(high) + "]");
  }
  std::uintmax_t iterations = 200;
  const auto f = [&](double x) { return power(x) - target; };
  const auto bracket = bm::tools::toms748_solve(f, low, high, at_low, at_high,
                                                bm::tools::eps_tolerance<double>(50), iterations);
  return 0.5 * (bracket.first + bracket.second);
}

}  // namespace

TTestDesign parse_t_test_design(std::string_view text) {
  if (text == "two-sample") return TTestDesign::two_sample;
  if (text == "one-sample") return TTestDesign::one_sample;
  if (text == "paired") return TTestDesign::paired;
  throw InputError("t-test design must be two-sample, one-sample or paired, got '" +
                   std::string(text) + "'");
}

double t_test_power(double d, double n, TTestDesign design, double alpha, Alternative alternative) {
  require_alpha(alpha);
  if (!std::isfinite(d)) throw InputError("effect size d must be a finite number");
  if (!(n >= 2)) throw InputError("sample size n must be at least 2, got " + std::to_string(n));
  const double s = samples_per_unit(design);
  const double df = (n - 1) * s;
  const double ncp = std::sqrt(n / s) * d;
  const bm::students_t_distribution<double> central(df);
  const bm::non_central_t_distribution<double> shifted(df, ncp);
  switch (alternative) {
    case Alternative::two_sided: {
      const double q = bm::quantile(bm::complement(central, alpha / 2));
      return bm::cdf(bm::complement(shifted, q)) + bm::cdf(shifted, -q);
    }
    case Alternative::greater:
      return bm::cdf(bm::complement(shifted, bm::quantile(bm::complement(central, alpha))));
    case Alternative::less:
      return bm::cdf(shifted, bm::quantile(central, alpha));
  }
  return 0;
}

double t_test_sample_size(double d, double power, TTestDesign design, double alpha,
                          Alternative alternative) {
  require_alpha(alpha);
  require_power(power);
  if (!std::isfinite(d) || d == 0) throw InputError("effect size d must be a non-zero number");
  return solve_for_n([&](double n) { return t_test_power(d, n, design, alpha, alternative); },
                     power, 2 + 1e-10, "t-test sample size");
}

double t_test_effect_size(double n, double power, TTestDesign design, double alpha,
                          Alternative alternative) {
  require_alpha(alpha);
  require_power(power);
  const double sign = alternative == Alternative::less ? -1.0 : 1.0;
  return sign * solve_in_bracket(
                    [&](double d) { return t_test_power(sign * d, n, design, alpha, alternative); },
                    power, 1e-7, 10, "t-test effect size");
}

double anova_power(int groups, double n_per_group, double f, double alpha) {
  require_alpha(alpha);
  if (groups < 2)
    throw InputError("a one-way ANOVA needs at least 2 groups, got " + std::to_string(groups));
  if (!(n_per_group > 1)) {
    throw InputError("n per group must be greater than 1, got " + std::to_string(n_per_group));
  }
  if (!(f >= 0) || !std::isfinite(f))
    throw InputError("effect size f must be a non-negative number");
  const double k = groups;
  // λ = k n f² = f² (u + v + 1) with u = k − 1, v = k (n − 1): the f² test.
  return f2_power(k - 1, (n_per_group - 1) * k, f * f, alpha);
}

double anova_sample_size(int groups, double f, double power, double alpha) {
  require_alpha(alpha);
  require_power(power);
  if (!(f > 0) || !std::isfinite(f)) throw InputError("effect size f must be a positive number");
  return solve_for_n([&](double n) { return anova_power(groups, n, f, alpha); }, power, 2 + 1e-10,
                     "ANOVA sample size");
}

double anova_effect_size(int groups, double n_per_group, double power, double alpha) {
  require_alpha(alpha);
  require_power(power);
  return solve_in_bracket([&](double f) { return anova_power(groups, n_per_group, f, alpha); },
                          power, 1e-7, 100, "ANOVA effect size");
}

double f2_power(double u, double v, double f2, double alpha) {
  require_alpha(alpha);
  if (!(u > 0) || !(v > 0)) throw InputError("F test degrees of freedom must be positive");
  if (!(f2 >= 0) || !std::isfinite(f2))
    throw InputError("effect size f2 must be a non-negative number");
  const double lambda = f2 * (u + v + 1);
  const bm::fisher_f_distribution<double> central(u, v);
  const double q = bm::quantile(bm::complement(central, alpha));
  if (lambda == 0) return alpha;
  const bm::non_central_f_distribution<double> shifted(u, v, lambda);
  return bm::cdf(bm::complement(shifted, q));
}

double cohen_f_from_eta_sq(double eta_sq) {
  if (!(eta_sq >= 0 && eta_sq < 1)) {
    throw InputError("eta squared must be in [0, 1), got " + std::to_string(eta_sq));
  }
  return std::sqrt(eta_sq / (1 - eta_sq));
}

}  // namespace persuade::analysis
