// NIST StRD one-way ANOVA reference sets (https://www.itl.nist.gov/div898/strd/,
// public domain; copies in tests/data/stats/nist_anova/). The certified
// values below are copied from lines 41-42 of each .dat file.
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "persuade/analysis/anova.hpp"
#include "persuade/analysis/table.hpp"
#include "test_support.hpp"

namespace {

using persuade::analysis::AnovaResult;
using persuade::analysis::Factor;
using persuade::analysis::SsType;

struct NistSet {
  const char* name;
  double f;
  double ss_between;
  double ss_within;
  double min_digits;  // required log relative error (correct significant digits)
};

// Lower and average difficulty: ≥ 9 digits; higher (SmLs07–09): ≥ 4, the
// most that parsing 1000000000000.4 into a double leaves.
const NistSet kSets[] = {
    {"SiRstv", 1.18046237440255E+00, 5.11462616000000E-02, 2.16636560000000E-01, 9},
    {"SmLs01", 2.10000000000000E+01, 1.68000000000000E+00, 1.80000000000000E+00, 9},
    {"SmLs02", 2.01000000000000E+02, 1.60800000000000E+01, 1.80000000000000E+01, 9},
    {"SmLs03", 2.00100000000000E+03, 1.60080000000000E+02, 1.80000000000000E+02, 9},
    {"AtmWtAg", 1.59467335677930E+01, 3.63834187500000E-09, 1.04951729166667E-08, 9},
    {"SmLs04", 2.10000000000000E+01, 1.68000000000000E+00, 1.80000000000000E+00, 9},
    {"SmLs05", 2.01000000000000E+02, 1.60800000000000E+01, 1.80000000000000E+01, 9},
    {"SmLs06", 2.00100000000000E+03, 1.60080000000000E+02, 1.80000000000000E+02, 9},
    {"SmLs07", 2.10000000000000E+01, 1.68000000000000E+00, 1.80000000000000E+00, 4},
    {"SmLs08", 2.01000000000000E+02, 1.60800000000000E+01, 1.80000000000000E+01, 4},
    {"SmLs09", 2.00100000000000E+03, 1.60080000000000E+02, 1.80000000000000E+02, 4},
};

struct NistData {
  std::vector<double> y;  // deviations from the first value (DataTable::centred_numbers)
  Factor group{"group", {}};
};

// Data start after the last line beginning with "Data:" (line 60): "group value".
NistData read_nist(const std::string& name) {
  const auto path = persuade::testing::test_data_dir() / "stats" / "nist_anova" / (name + ".dat");
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  // Rewritten as CSV and read the way `persuade stats anova` reads data.
  std::string csv = "group,value\n";
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    if (++number <= 60) continue;
    std::istringstream fields(line);
    std::string group, value;
    if (fields >> group >> value) csv += group + "," + value + "\n";
  }
  const auto table = persuade::analysis::DataTable::parse(csv, name);
  NistData d;
  d.y = table.centred_numbers("value").deviations;
  d.group.values = table.texts("group");
  return d;
}

// Log relative error: the number of correct significant digits.
double digits(double value, double certified) {
  const double rel = std::fabs(value - certified) / std::fabs(certified);
  return rel == 0 ? 16.0 : std::min(16.0, -std::log10(rel));
}

class NistAnova : public ::testing::TestWithParam<NistSet> {};

TEST_P(NistAnova, OneWayReachesCertifiedDigits) {
  const NistSet& set = GetParam();
  const NistData d = read_nist(set.name);
  const AnovaResult r = persuade::analysis::one_way_anova(d.y, d.group);
  ASSERT_EQ(r.effects.size(), 1u);
  const auto& e = r.effects[0];
  std::cout << set.name << " one-way: F digits " << digits(e.F, set.f) << ", SS between "
            << digits(e.ss, set.ss_between) << ", SS within " << digits(e.ss_error, set.ss_within)
            << "\n";
  EXPECT_GE(digits(e.F, set.f), set.min_digits) << e.F;
  EXPECT_GE(digits(e.ss, set.ss_between), set.min_digits) << e.ss;
  EXPECT_GE(digits(e.ss_error, set.ss_within), set.min_digits) << e.ss_error;
}

TEST_P(NistAnova, LeastSquaresModelReachesCertifiedDigitsForEverySsType) {
  const NistSet& set = GetParam();
  const NistData d = read_nist(set.name);
  for (SsType type : {SsType::type1, SsType::type2, SsType::type3}) {
    const std::vector<Factor> factors{d.group};
    const AnovaResult r = persuade::analysis::factorial_anova(d.y, factors, type);
    ASSERT_EQ(r.effects.size(), 1u);
    std::cout << set.name << " QR type " << static_cast<int>(type) << ": F digits "
              << digits(r.effects[0].F, set.f) << "\n";
    EXPECT_GE(digits(r.effects[0].F, set.f), set.min_digits) << r.effects[0].F;
  }
}

INSTANTIATE_TEST_SUITE_P(StRD, NistAnova, ::testing::ValuesIn(kSets),
                         [](const auto& test_info) { return std::string(test_info.param.name); });

}  // namespace
