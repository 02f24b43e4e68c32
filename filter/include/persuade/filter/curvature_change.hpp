#pragma once
// Curvature change maps ΔC(x) of Kim & Varshney 2008, §5.2: how strongly the
// persuasion filter sharpens (ΔC > 0) or smooths (ΔC < 0) a vertex at
// distance x from the centre of a region of interest of radius r (x and r in
// the mesh's length unit; see distance_field.hpp for dist(v)).
//
// All functions are pure and thread-safe.
#include <string_view>

namespace persuade::filter {

/// λ+ (peak sharpening, inside the region) and λ− (depth of the smoothing
/// ring around it). The paper uses 0.1 ≤ λ− ≤ λ+ ≤ 0.3.
struct CurvatureChangeParams {
  double lambda_plus = 0.2;
  double lambda_minus = 0.2;
};

/// Throws InputError unless 0.1 ≤ λ− ≤ λ+ ≤ 0.3 (the paper's range); with
/// `force` only finiteness and λ± ≥ 0 are required.
void validate_curvature_change_params(const CurvatureChangeParams& params, bool force);

/// The paper's compactly supported radial bump
/// g(ρ, σ) = (1 − ρ/2σ)³ (3ρ/2σ + 1) for 0 ≤ ρ ≤ 2σ, 0 beyond (σ > 0).
double radial_bump(double rho, double sigma);

/// The piecewise degree-4 approximation ΔC(x) = d(x) + w(x)·g(ρ(x), σ(x)):
///   x < 7/8 r          λ+
///   7/8 r ≤ x < 10/8 r −λ− + (λ+ + λ−)·g(x − 7/8 r, 3/16 r)
///   10/8 r ≤ x < 2 r   −λ−
///   2 r ≤ x < 3 r      −λ−·g(x − 2r, r/2)
///   3 r ≤ x            0
/// C¹ everywhere; C² inside each piece and at 10/8 r and 3 r, but only C¹ at
/// 7/8 r and 2 r (g''(0) ≠ 0). r > 0; x may be negative (treated as inside).
double approx_curvature_change(double x, double r, const CurvatureChangeParams& params);

/// How the Gaussian filter's σ is matched to the persuasion map's area
/// (paper: "the area under its curve equal to that under the persuasion
/// filter curve (to equalize the changes introduced by the two filters)").
enum class GaussianAreaRule {
  /// ∫₀^∞ G = ∫₀^∞ |ΔC|: the total change introduced by both filters is the
  /// same. Always solvable for 0.1 ≤ λ− ≤ λ+ ≤ 0.3 (σ/r = 1.018 at λ+ = λ−).
  absolute_change,
  /// ∫₀^∞ G = ∫₀^∞ max(ΔC, 0): only the sharpening part. Not solvable in
  /// the paper's λ range: ∫ max(ΔC, 0) ≤ 0.9913 λ+ r < λ+ r, the area of
  /// G's plateau alone, so the rule throws InputError there.
  positive_part,
};

/// Parses "absolute" / "positive"; throws InputError naming `what`.
GaussianAreaRule parse_gaussian_area_rule(std::string_view text, std::string_view what);

/// ∫₀^∞ max(ΔC(x), 0) dx (closed form per piece plus a root of the quartic),
/// in units of length·λ.
double approx_positive_area(double r, const CurvatureChangeParams& params);
/// ∫₀^∞ |ΔC(x)| dx.
double approx_absolute_area(double r, const CurvatureChangeParams& params);

/// σ of the Gaussian fall-off G(x) = λ+ for x ≤ r, λ+·exp(−(x − r)²/2σ²)
/// beyond, whose area ∫₀^∞ G = λ+ (r + σ√(π/2)) matches the persuasion map
/// by `rule`. Throws InputError when no σ > 0 exists.
double gaussian_sigma(double r, const CurvatureChangeParams& params, GaussianAreaRule rule);

/// The Gaussian map G(x) above (paper Fig. 3b).
double gaussian_curvature_change(double x, double r, double lambda_plus, double sigma);

}  // namespace persuade::filter
