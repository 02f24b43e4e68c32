// Holm and Bonferroni against R's p.adjust (r_reference/all_reference.R):
// p <- c(0.01, 0.04, 0.03, 0.005, 0.2, NA, 0.5).
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "persuade/analysis/correction.hpp"
#include "persuade/core/error.hpp"

namespace {

using namespace persuade::analysis;
const double kNan = std::numeric_limits<double>::quiet_NaN();

void expect_same(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (std::isnan(want[i])) {
      EXPECT_TRUE(std::isnan(got[i])) << i;
    } else {
      EXPECT_NEAR(got[i], want[i], 1e-15) << i;
    }
  }
}

const std::vector<double> kP{0.01, 0.04, 0.03, 0.005, 0.2, kNan, 0.5};

TEST(Correction, HolmMatchesPAdjust) {
  expect_same(holm(kP), {0.05, 0.12, 0.12, 0.03, 0.4, kNan, 0.5});
}

TEST(Correction, BonferroniMatchesPAdjust) {
  expect_same(bonferroni(kP), {0.06, 0.24, 0.18, 0.03, 1.0, kNan, 1.0});
}

TEST(Correction, ParsesNamesAndRejectsOthers) {
  EXPECT_EQ(parse_correction("holm"), Correction::holm);
  EXPECT_THROW(parse_correction("fdr"), persuade::InputError);
  const std::vector<double> bad{0.5, 1.5};
  EXPECT_THROW(holm(bad), persuade::InputError);
}

}  // namespace
