#include "persuade/filter/curvature_change.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "persuade/core/error.hpp"

namespace persuade::filter {
namespace {

constexpr double kR = 2.5;  // any radius: the map scales with r
const CurvatureChangeParams kEqual{0.2, 0.2};
const CurvatureChangeParams kUnequal{0.3, 0.1};

double dc(double x, const CurvatureChangeParams& p = kEqual) {
  return approx_curvature_change(x, kR, p);
}

// The paper's formula written out independently of the implementation.
double paper_formula(double x, double r, double lp, double lm) {
  const auto g = [](double rho, double sigma) {
    const double a = rho / (2 * sigma);
    return rho <= 2 * sigma ? std::pow(1 - a, 3) * (3 * a + 1) : 0.0;
  };
  if (x < 7.0 / 8 * r) return lp;
  if (x < 10.0 / 8 * r) return -lm + (lp + lm) * g(x - 7.0 / 8 * r, 3.0 / 16 * r);
  if (x < 2 * r) return -lm;
  if (x < 3 * r) return -lm * g(x - 2 * r, r / 2);
  return 0;
}

TEST(CurvatureChange, EqualsThePaperFormulaAtAndAroundItsBreakpoints) {
  for (const auto& p : {kEqual, kUnequal}) {
    for (double b : {0.0, 7.0 / 8, 10.0 / 8, 2.0, 3.0, 4.0}) {
      for (double off : {-1e-9, 0.0, 1e-9, 0.01, -0.01}) {
        const double x = (b + off) * kR;
        EXPECT_NEAR(dc(x, p), paper_formula(x, kR, p.lambda_plus, p.lambda_minus), 1e-12)
            << "x/r = " << b + off;
      }
    }
    // The values the pieces meet at.
    EXPECT_DOUBLE_EQ(dc(7.0 / 8 * kR, p), p.lambda_plus);
    EXPECT_NEAR(dc(10.0 / 8 * kR, p), -p.lambda_minus, 1e-15);
    EXPECT_NEAR(dc(2 * kR, p), -p.lambda_minus, 1e-15);
    EXPECT_NEAR(dc(3 * kR, p), 0.0, 1e-15);
  }
}

double first_derivative(double x, double h) {
  return (dc(x + h) - dc(x - h)) / (2 * h);
}
double second_derivative(double x, double h) {
  return (dc(x + h) - 2 * dc(x) + dc(x - h)) / (h * h);
}
double one_sided_second(double x, double h, int side) {
  return (dc(x + 2 * side * h) - 2 * dc(x + side * h) + dc(x)) / (h * h);
}

TEST(CurvatureChange, IsC1EverywhereWithNoJumpsInValueOrSlope) {
  const double h = 1e-6 * kR;
  for (double x = 0.01 * kR; x < 3.5 * kR; x += 0.0137 * kR) {
    ASSERT_NEAR(dc(x + h), dc(x - h), 1e-5) << "value jump at x/r = " << x / kR;
  }
  for (double b : {7.0 / 8, 10.0 / 8, 2.0, 3.0}) {
    const double x = b * kR;
    // Left and right slopes at each join agree (both are 0 there).
    const double left = (dc(x) - dc(x - h)) / h;
    const double right = (dc(x + h) - dc(x)) / h;
    EXPECT_NEAR(left, right, 1e-5) << "slope jump at x/r = " << b;
    EXPECT_NEAR(first_derivative(x, h), 0.0, 1e-5);
  }
}

TEST(CurvatureChange, IsC2InsidePiecesButOnlyC1AtSevenEighthsAndTwoR) {
  const double h = 1e-4 * kR;
  // Inside each piece the second difference changes by O(h * third
  // derivative) only (< 24 at r = 2.5, so < 0.006 per step): no jumps.
  const double smooth = 0.02;
  for (double x = 0.88 * kR; x < 1.245 * kR; x += 0.01 * kR) {
    EXPECT_NEAR(second_derivative(x, h), second_derivative(x + h, h), smooth) << x / kR;
  }
  // g''(0) = −12 / (2σ)²: the second derivative jumps at 7/8 r and 2 r.
  const double lp = kEqual.lambda_plus, lm = kEqual.lambda_minus;
  const double jump_78 = (lp + lm) * -12.0 / std::pow(2 * 3.0 / 16 * kR, 2);
  EXPECT_NEAR(one_sided_second(7.0 / 8 * kR, h, +1) - one_sided_second(7.0 / 8 * kR, h, -1),
              jump_78, 0.01 * std::abs(jump_78));
  const double jump_2 = -lm * -12.0 / std::pow(kR, 2);
  EXPECT_NEAR(one_sided_second(2 * kR, h, +1) - one_sided_second(2 * kR, h, -1), jump_2,
              0.01 * std::abs(jump_2));
  // g''(2σ) = 0: C² at 10/8 r and 3 r.
  for (double b : {10.0 / 8, 3.0}) {
    EXPECT_NEAR(one_sided_second(b * kR, h, +1) - one_sided_second(b * kR, h, -1), 0.0, smooth)
        << "x/r = " << b;
  }
}

// Reference areas from SciPy 1.10 quad over the paper formula (r = 1):
//   /usr/bin/python3 -c "...quad(lambda x: max(dc(x,lp,lm),0), 0, 4, points=[7/8,10/8,2,3])"
TEST(CurvatureChange, AreasMatchIndependentQuadrature) {
  EXPECT_NEAR(approx_positive_area(1.0, kEqual) / 0.2, 0.9629249700, 1e-9);
  EXPECT_NEAR(approx_absolute_area(1.0, kEqual), 0.4551699880, 1e-9);
  EXPECT_NEAR(approx_absolute_area(1.0, kUnequal), 0.4247777312, 1e-9);
  EXPECT_NEAR(approx_positive_area(1.0, {2.34, 0.28}) / 2.34, 1.0088915848, 1e-9);
  EXPECT_NEAR(approx_absolute_area(kR, kEqual), kR * 0.4551699880, 1e-9);
}

double integrate_gaussian_map(double r, double lp, double sigma) {
  // Midpoint rule far past the fall-off; independent of the closed form.
  const int n = 400000;
  const double end = r + 12 * sigma;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    sum += gaussian_curvature_change((i + 0.5) * end / n, r, lp, sigma);
  }
  return sum * end / n;
}

TEST(CurvatureChange, GaussianMapHasTheSameAbsoluteAreaAsThePersuasionMap) {
  for (const auto& p : {kEqual, kUnequal}) {
    const double sigma = gaussian_sigma(kR, p, GaussianAreaRule::absolute_change);
    EXPECT_NEAR(integrate_gaussian_map(kR, p.lambda_plus, sigma), approx_absolute_area(kR, p),
                1e-6);
  }
  EXPECT_NEAR(gaussian_sigma(1.0, kEqual, GaussianAreaRule::absolute_change), 1.0179809690, 1e-8);
  EXPECT_NEAR(gaussian_sigma(1.0, kUnequal, GaussianAreaRule::absolute_change), 0.3318607508, 1e-8);
  EXPECT_DOUBLE_EQ(gaussian_curvature_change(0.5 * kR, kR, 0.2, 1.0), 0.2);
}

TEST(CurvatureChange, PositivePartRuleIsUnsolvableInThePapersRange) {
  try {
    gaussian_sigma(1.0, kEqual, GaussianAreaRule::positive_part);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "Gaussian map: no sigma > 0 gives the same area as the persuasion map under the "
                 "'positive' rule (map area 0.192585 r, plateau alone 0.2 r); use --gaussian-area "
                 "absolute");
  }
  // Solvable when λ+ ≫ λ− (Fig. 3a's 2.34 / 0.28): σ/r from SciPy 0.0070944583.
  EXPECT_NEAR(gaussian_sigma(1.0, {2.34, 0.28}, GaussianAreaRule::positive_part), 0.0070944583,
              1e-8);
}

TEST(CurvatureChange, LambdaRangeIsValidatedUnlessForced) {
  EXPECT_NO_THROW(validate_curvature_change_params({0.2, 0.2}, false));
  EXPECT_NO_THROW(validate_curvature_change_params({0.3, 0.1}, false));
  try {
    validate_curvature_change_params({0.35, 0.2}, false);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "lambda out of range: need 0.1 <= lambda-minus <= lambda-plus <= 0.3 (got "
                 "lambda-plus 0.35, lambda-minus 0.2); use --force to override");
  }
  EXPECT_THROW(validate_curvature_change_params({0.1, 0.2}, false), InputError);
  EXPECT_NO_THROW(validate_curvature_change_params({0.35, 0.2}, true));
  EXPECT_THROW(validate_curvature_change_params({-0.1, 0.2}, true), InputError);
}

}  // namespace
}  // namespace persuade::filter
