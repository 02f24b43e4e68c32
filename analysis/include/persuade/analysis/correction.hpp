#pragma once
// Multiple-comparison corrections of p-values, identical to R's p.adjust:
//   bonferroni: min(1, m p_i);
//   holm: step-down, p_(i) → max_{j≤i} min(1, (m − j + 1) p_(j)).
// NaN p-values are passed through and do not count in m (as p.adjust with
// na.rm semantics: R counts only non-NA values). Pure, thread-safe.
#include <span>
#include <string_view>
#include <vector>

namespace persuade::analysis {

enum class Correction { none, bonferroni, holm };
/// "none" | "bonferroni" | "holm"; throws InputError otherwise.
Correction parse_correction(std::string_view text);

std::vector<double> bonferroni(std::span<const double> p);
std::vector<double> holm(std::span<const double> p);
std::vector<double> adjust_p_values(std::span<const double> p, Correction correction);

}  // namespace persuade::analysis
