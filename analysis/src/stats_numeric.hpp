#pragma once
// Private numeric helpers of the statistics code: compensated sums,
// two-pass means and variances, and distribution tails (Boost.Math).
#include <cmath>
#include <cstddef>
#include <span>

namespace persuade::analysis::detail {

/// Neumaier's compensated summation: the error of each addition is carried
/// separately, so sums of many terms of mixed magnitude stay accurate to a
/// few ulps independent of the count.
class CompensatedSum {
 public:
  void add(double x) {
    const double t = sum_ + x;
    if (std::fabs(sum_) >= std::fabs(x)) {
      compensation_ += (sum_ - t) + x;
    } else {
      compensation_ += (x - t) + sum_;
    }
    sum_ = t;
  }
  double value() const { return sum_ + compensation_; }

 private:
  double sum_ = 0;
  double compensation_ = 0;
};

/// Mean refined by a second pass: m0 = Σx/n, then m0 + Σ(x − m0)/n, which
/// removes the rounding error of the first pass.
double mean(std::span<const double> x);
/// Σ (x − centre)², compensated.
double sum_sq_about(std::span<const double> x, double centre);
/// Sample variance (n − 1 denominator), two-pass.
double variance(std::span<const double> x);

/// Upper tail P(F > f) of the F(df1, df2) distribution; NaN for NaN f;
/// 0 for f = +inf.
double f_upper_tail(double f, double df1, double df2);
/// P(T > t) and P(T < t) for Student's t with df degrees of freedom.
double t_upper_tail(double t, double df);
double t_lower_tail(double t, double df);
/// Quantile of Student's t: P(T < q) = probability.
double t_quantile(double probability, double df);

}  // namespace persuade::analysis::detail
