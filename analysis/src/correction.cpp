#include "persuade/analysis/correction.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "persuade/core/error.hpp"

namespace persuade::analysis {
namespace {

std::size_t count_finite(std::span<const double> p) {
  return static_cast<std::size_t>(
      std::count_if(p.begin(), p.end(), [](double v) { return !std::isnan(v); }));
}

void require_probabilities(std::span<const double> p) {
  for (double v : p) {
    if (!std::isnan(v) && !(v >= 0 && v <= 1)) {
      throw InputError("p-values must lie in [0, 1], got " + std::to_string(v));
    }
  }
}

}  // namespace

Correction parse_correction(std::string_view text) {
  if (text == "none") return Correction::none;
  if (text == "bonferroni") return Correction::bonferroni;
  if (text == "holm") return Correction::holm;
  throw InputError("correction must be none, bonferroni or holm, got '" + std::string(text) + "'");
}

std::vector<double> bonferroni(std::span<const double> p) {
  require_probabilities(p);
  const double m = static_cast<double>(count_finite(p));
  std::vector<double> out(p.begin(), p.end());
  for (double& v : out) {
    if (!std::isnan(v)) v = std::min(1.0, m * v);
  }
  return out;
}

std::vector<double> holm(std::span<const double> p) {
  require_probabilities(p);
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isnan(p[i])) order.push_back(i);
  }
  // Stable sort keeps R's tie order (p.adjust uses order(), also stable).
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> out(p.begin(), p.end());
  const std::size_t m = order.size();
  double running_max = 0;
  for (std::size_t rank = 0; rank < m; ++rank) {
    const double scaled = std::min(1.0, static_cast<double>(m - rank) * p[order[rank]]);
    running_max = std::max(running_max, scaled);
    out[order[rank]] = running_max;
  }
  return out;
}

std::vector<double> adjust_p_values(std::span<const double> p, Correction correction) {
  switch (correction) {
    case Correction::none:
      require_probabilities(p);
      return {p.begin(), p.end()};
    case Correction::bonferroni:
      return bonferroni(p);
    case Correction::holm:
      return holm(p);
  }
  return {p.begin(), p.end()};
}

}  // namespace persuade::analysis
