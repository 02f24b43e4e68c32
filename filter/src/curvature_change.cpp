#include "persuade/filter/curvature_change.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "persuade/core/error.hpp"

namespace persuade::filter {
namespace {

// g in the normalised variable t = ρ / 2σ ∈ [0, 1]: (1 − t)³(3t + 1) expanded.
double bump_of_t(double t) {
  return 1.0 + t * t * (-6.0 + t * (8.0 - 3.0 * t));
}

// ∫₀ᵗ g(s) ds; equals 0.4 at t = 1.
double bump_integral(double t) {
  return t * (1.0 + t * t * (-2.0 + t * (2.0 - 0.6 * t)));
}

// The t at which the 7/8 r … 10/8 r transition crosses zero:
// g(t) = λ− / (λ+ + λ−); g decreases monotonically on [0, 1].
double transition_zero(const CurvatureChangeParams& p) {
  const double total = p.lambda_plus + p.lambda_minus;
  if (total <= 0) return 0.0;
  const double level = p.lambda_minus / total;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (bump_of_t(mid) > level ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::string number(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

void validate_curvature_change_params(const CurvatureChangeParams& p, bool force) {
  const double lp = p.lambda_plus, lm = p.lambda_minus;
  if (!std::isfinite(lp) || !std::isfinite(lm) || lp < 0 || lm < 0) {
    throw InputError("--lambda-plus/--lambda-minus must be finite and non-negative (got " +
                     number(lp) + ", " + number(lm) + ")");
  }
  if (force) return;
  if (!(0.1 <= lm && lm <= lp && lp <= 0.3)) {
    throw InputError(
        std::string("lambda out of range: need 0.1 <= lambda-minus <= lambda-plus <= 0.3 (got ") +
        "lambda-plus " + number(lp) + ", lambda-minus " + number(lm) +
        "); use --force to override");
  }
}

double radial_bump(double rho, double sigma) {
  const double t = rho / (2.0 * sigma);
  if (t < 0) return 1.0;
  return t <= 1.0 ? bump_of_t(t) : 0.0;
}

double approx_curvature_change(double x, double r, const CurvatureChangeParams& p) {
  const double lp = p.lambda_plus, lm = p.lambda_minus;
  if (x < 0.875 * r) return lp;
  if (x < 1.25 * r) return -lm + (lp + lm) * radial_bump(x - 0.875 * r, 0.1875 * r);
  if (x < 2.0 * r) return -lm;
  if (x < 3.0 * r) return -lm * radial_bump(x - 2.0 * r, 0.5 * r);
  return 0.0;
}

GaussianAreaRule parse_gaussian_area_rule(std::string_view text, std::string_view what) {
  if (text == "absolute") return GaussianAreaRule::absolute_change;
  if (text == "positive") return GaussianAreaRule::positive_part;
  throw InputError(std::string(what) + ": expected 'absolute' or 'positive', got '" +
                   std::string(text) + "'");
}

double approx_positive_area(double r, const CurvatureChangeParams& p) {
  const double t0 = transition_zero(p);
  const double transition =
      0.375 * r * ((p.lambda_plus + p.lambda_minus) * bump_integral(t0) - p.lambda_minus * t0);
  return 0.875 * r * p.lambda_plus + transition;
}

double approx_absolute_area(double r, const CurvatureChangeParams& p) {
  const double t0 = transition_zero(p);
  const double total = p.lambda_plus + p.lambda_minus;
  const double negative_transition =
      0.375 * r * (p.lambda_minus * (1.0 - t0) - total * (bump_integral(1.0) - bump_integral(t0)));
  const double plateau = 0.75 * r * p.lambda_minus;             // 10/8 r … 2 r
  const double tail = p.lambda_minus * r * bump_integral(1.0);  // 2 r … 3 r
  return approx_positive_area(r, p) + negative_transition + plateau + tail;
}

double gaussian_sigma(double r, const CurvatureChangeParams& p, GaussianAreaRule rule) {
  const double target = rule == GaussianAreaRule::absolute_change ? approx_absolute_area(r, p)
                                                                  : approx_positive_area(r, p);
  const double plateau = p.lambda_plus * r;
  const double sigma = (target - plateau) / (p.lambda_plus * std::sqrt(std::numbers::pi / 2.0));
  if (!(sigma > 0) || !std::isfinite(sigma)) {
    throw InputError(
        std::string("Gaussian map: no sigma > 0 gives the same area as the persuasion map") +
        " under the '" + (rule == GaussianAreaRule::absolute_change ? "absolute" : "positive") +
        "' rule (map area " + number(target / r) + " r, plateau alone " + number(plateau / r) +
        " r); use --gaussian-area absolute");
  }
  return sigma;
}

double gaussian_curvature_change(double x, double r, double lambda_plus, double sigma) {
  if (x <= r) return lambda_plus;
  const double u = (x - r) / sigma;
  return lambda_plus * std::exp(-0.5 * u * u);
}

}  // namespace persuade::filter
