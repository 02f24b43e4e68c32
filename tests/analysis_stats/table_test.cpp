#include <gtest/gtest.h>

#include "persuade/analysis/table.hpp"
#include "persuade/core/error.hpp"

namespace {

using persuade::analysis::DataTable;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const persuade::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DataTable, ReadsQuotedCellsBomAndCrLf) {
  const DataTable t = DataTable::parse(
      "\xEF\xBB\xBFname,value\r\n\"Smith, J\",1.5\r\n\"say \"\"hi\"\"\", 2\r\n", "t.csv");
  ASSERT_EQ(t.row_count(), 2u);
  EXPECT_EQ(t.column_names(), (std::vector<std::string>{"name", "value"}));
  EXPECT_EQ(t.cell(0, 0), "Smith, J");
  EXPECT_EQ(t.cell(1, 0), "say \"hi\"");
  EXPECT_EQ(t.numbers("value"), (std::vector<double>{1.5, 2}));
}

TEST(DataTable, TabSeparatedWhenTheHeaderHasTabsAndNoCommas) {
  const DataTable t = DataTable::parse("a\tb\n1\t2\n", "t.tsv");
  EXPECT_EQ(t.numbers("b"), (std::vector<double>{2}));
}

TEST(DataTable, LinesCountBlankLinesAndMultiLineCells) {
  const DataTable t = DataTable::parse("a,b\n\n\"x\ny\",1\nz,oops\n", "t.csv");
  EXPECT_EQ(t.line_of_row(0), 3);
  EXPECT_EQ(t.line_of_row(1), 5);
  EXPECT_EQ(error_of([&] { t.numbers("b"); }),
            "t.csv:5:2: column 'b': expected a number, got 'oops'");
}

TEST(DataTable, HeaderLocationCountsBlankLinesBeforeTheHeader) {
  const DataTable t = DataTable::parse("\n\nscore,group\n1,a\n", "h.csv");
  EXPECT_EQ(t.header_location(1).to_string(), "h.csv:3:2");
  EXPECT_EQ(t.line_of_row(0), 4);
  EXPECT_EQ(error_of([&] { t.require_column("x"); }),
            "h.csv:3: no column 'x' (columns: score, group)");
}

TEST(DataTable, CentredNumbersKeepDigitsLostToLeadingConstants) {
  // 1000000000000.4 − 1000000000000.3 is 0.1 to ~1e-7 in long double, but
  // only ~1e-4 after rounding each value to double (ulp at 1e12 ≈ 1.2e-4).
  const DataTable t = DataTable::parse("v\n1000000000000.3\n1000000000000.4\n", "c.csv");
  const auto c = t.centred_numbers("v");
  EXPECT_EQ(c.reference, 1000000000000.3);
  EXPECT_EQ(c.deviations[0], 0.0);
  EXPECT_NEAR(c.deviations[1], 0.1, 1e-6);
}

TEST(DataTable, ErrorsNameFileLineAndColumn) {
  EXPECT_EQ(error_of([] { DataTable::parse("", "e.csv"); }),
            "e.csv: empty file (expected a header line)");
  EXPECT_EQ(error_of([] { DataTable::parse("a,b\n1,2\n3\n", "r.csv"); }),
            "r.csv:3: expected 2 fields as in the header, found 1");
  EXPECT_EQ(error_of([] { DataTable::parse("a,a\n", "d.csv"); }),
            "d.csv:1:2: duplicate column name 'a'");
  EXPECT_EQ(error_of([] { DataTable::parse("a,b\n\"1,2\n", "q.csv"); }),
            "q.csv:2: unterminated quoted field");
  const DataTable t = DataTable::parse("score,group\n1,\n,x\n", "c.csv");
  EXPECT_EQ(error_of([&] { t.require_column("scroe"); }),
            "c.csv:1: no column 'scroe' (did you mean 'score'?)");
  EXPECT_EQ(error_of([&] { t.require_column("zzzzzzz"); }),
            "c.csv:1: no column 'zzzzzzz' (columns: score, group)");
  EXPECT_EQ(error_of([&] { t.numbers("score"); }),
            "c.csv:3:1: column 'score': empty cell where a number is expected");
  EXPECT_EQ(error_of([&] { t.texts("group"); }), "c.csv:2:2: column 'group': empty cell");
  const DataTable n = DataTable::parse("v\nnan\n", "n.csv");
  EXPECT_EQ(error_of([&] { n.numbers("v"); }),
            "n.csv:2:1: column 'v': expected a finite number, got 'nan'");
}

TEST(DataTable, MissingFileIsAnInputError) {
  EXPECT_EQ(error_of([] { DataTable::read_file("/nonexistent/x.csv"); }),
            "/nonexistent/x.csv: cannot read file");
}

}  // namespace
