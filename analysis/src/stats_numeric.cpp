#include "stats_numeric.hpp"

#include <limits>

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>

namespace persuade::analysis::detail {

double mean(std::span<const double> x) {
  if (x.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double n = static_cast<double>(x.size());
  CompensatedSum first;
  for (double v : x) first.add(v);
  const double m0 = first.value() / n;
  CompensatedSum correction;
  for (double v : x) correction.add(v - m0);
  return m0 + correction.value() / n;
}

double sum_sq_about(std::span<const double> x, double centre) {
  CompensatedSum s;
  for (double v : x) {
    const double d = v - centre;
    s.add(d * d);
  }
  return s.value();
}

double variance(std::span<const double> x) {
  if (x.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  return sum_sq_about(x, mean(x)) / static_cast<double>(x.size() - 1);
}

double f_upper_tail(double f, double df1, double df2) {
  if (std::isnan(f) || !(df1 > 0) || !(df2 > 0)) return std::numeric_limits<double>::quiet_NaN();
  if (std::isinf(f)) return 0.0;
  if (f <= 0) return 1.0;
  const boost::math::fisher_f_distribution<double> dist(df1, df2);
  return boost::math::cdf(boost::math::complement(dist, f));
}

double t_upper_tail(double t, double df) {
  if (std::isnan(t) || !(df > 0)) return std::numeric_limits<double>::quiet_NaN();
  if (std::isinf(t)) return t > 0 ? 0.0 : 1.0;
  const boost::math::students_t_distribution<double> dist(df);
  return boost::math::cdf(boost::math::complement(dist, t));
}

double t_lower_tail(double t, double df) {
  return t_upper_tail(-t, df);
}

double t_quantile(double probability, double df) {
  const boost::math::students_t_distribution<double> dist(df);
  return boost::math::quantile(dist, probability);
}

}  // namespace persuade::analysis::detail
