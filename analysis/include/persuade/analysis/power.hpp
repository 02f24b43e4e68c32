#pragma once
// Statistical power and required sample size, matching R's `pwr` package
// (pwr.t.test, pwr.anova.test, pwr.f2.test): the same formulas with the
// noncentral t and F distributions (Boost.Math). Sample sizes are the exact
// real-valued root (pwr's uniroot stops at ~1e-4); round up to plan a study.
//   t-tests: ncp = d · sqrt(n / s), df = s'(n − 1) with s = 2 (two-sample:
//     n per group, df = 2(n − 1)) or s = 1 (one-sample, paired: n pairs,
//     df = n − 1). Two-sided power counts both tails, as pwr.
//   one-way ANOVA: k groups of n, Cohen's f, λ = k n f², df = (k−1, k(n−1)).
//   f² (general linear model): u, v df, λ = f² (u + v + 1).
// Pure functions, thread-safe; impossible parameters (alpha ∉ (0,1), n too
// small, power ∉ (alpha, 1), unreachable power) throw persuade::InputError.
#include <string_view>

#include "persuade/analysis/ttest.hpp"

namespace persuade::analysis {

enum class TTestDesign { two_sample, one_sample, paired };
/// "two-sample" | "one-sample" | "paired"; throws InputError otherwise.
TTestDesign parse_t_test_design(std::string_view text);

/// Power of a t-test with effect size d (Cohen's d; paired: d_z) and n
/// (per group for two-sample, pairs for paired; real, ≥ 2).
double t_test_power(double d, double n, TTestDesign design, double alpha = 0.05,
                    Alternative alternative = Alternative::two_sided);
/// Smallest real n with t_test_power(d, n, ...) = power (d ≠ 0).
double t_test_sample_size(double d, double power, TTestDesign design, double alpha = 0.05,
                          Alternative alternative = Alternative::two_sided);

/// Smallest |d| reaching `power` with n (the minimal detectable effect, as
/// pwr.t.test(n =, power =)); negative for Alternative::less.
double t_test_effect_size(double n, double power, TTestDesign design, double alpha = 0.05,
                          Alternative alternative = Alternative::two_sided);

/// Power of a one-way ANOVA with k ≥ 2 groups of n (real, > 1) each and
/// Cohen's f (f = sqrt(η² / (1 − η²))).
double anova_power(int groups, double n_per_group, double f, double alpha = 0.05);
/// Real n per group reaching `power`.
double anova_sample_size(int groups, double f, double power, double alpha = 0.05);

/// Smallest Cohen's f reaching `power` with k groups of n.
double anova_effect_size(int groups, double n_per_group, double power, double alpha = 0.05);

/// Power of the F test of u numerator and v denominator df with effect f².
double f2_power(double u, double v, double f2, double alpha = 0.05);

/// Cohen's f from η² (or partial η²): sqrt(η² / (1 − η²)).
double cohen_f_from_eta_sq(double eta_sq);

}  // namespace persuade::analysis
