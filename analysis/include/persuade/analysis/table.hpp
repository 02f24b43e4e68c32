#pragma once
// A small in-memory CSV/TSV data table for the statistics commands: a header
// line naming the columns, then one row per line, cells kept as text and
// converted on request. Every conversion error names the file, the 1-based
// line and the 1-based column (field index) of the offending cell.
//
// Format: RFC 4180 quoting ("a,b" and "" inside quotes; quoted cells may span
// lines), comma-separated unless the header line contains a tab and no
// comma (then tab-separated). A UTF-8 byte-order mark, trailing '\r' and
// blank lines are ignored. Every row must have as many fields as the header.
//
// Thread safety: a DataTable is immutable after construction; concurrent
// reads are safe.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "persuade/core/error.hpp"

namespace persuade::analysis {

class DataTable {
 public:
  /// Reads and parses `path`. Throws InputError for a missing/unreadable
  /// file ("<path>: cannot read file"), an empty file ("<path>: empty file
  /// (expected a header line)"), duplicate or empty column names, an
  /// unterminated quote or a row with the wrong number of fields
  /// ("<path>:<line>: expected N fields as in the header, found M").
  static DataTable read_file(const std::filesystem::path& path);
  /// Parses `text`; `source_name` is used as the file name in messages.
  static DataTable parse(std::string_view text, std::string source_name);

  const std::string& source_name() const noexcept { return source_; }
  std::size_t row_count() const noexcept { return line_of_row_.size(); }
  std::size_t column_count() const noexcept { return names_.size(); }
  const std::vector<std::string>& column_names() const noexcept { return names_; }

  /// 0-based index of the column called `name` (exact match), if any.
  std::optional<std::size_t> find_column(std::string_view name) const;
  /// Like find_column, but throws InputError
  /// "<file>:1: no column 'x' (did you mean 'y'?)" or "... (columns: a, b)".
  std::size_t require_column(std::string_view name) const;

  /// Cell text, trimmed of surrounding blanks (quotes removed). 0-based.
  const std::string& cell(std::size_t row, std::size_t column) const {
    return cells_[row * names_.size() + column];
  }
  /// The cell as a number; throws InputError
  /// "<file>:<line>:<col>: column 'C': expected a number, got 'x'" (or
  /// "... empty cell where a number is expected").
  double number(std::size_t row, std::size_t column) const;
  /// Every cell of a column as numbers / as text (the latter errors on empty
  /// cells: "<file>:<line>:<col>: column 'C': empty cell").
  std::vector<double> numbers(std::string_view column_name) const;
  std::vector<std::string> texts(std::string_view column_name) const;

  /// A numeric column as deviations from a reference value (its first
  /// cell), subtracted in extended precision (long double, 64-bit mantissa)
  /// before rounding to double. Statistics that do not depend on location
  /// (ANOVA) use this: data with many constant leading digits (NIST SmLs07–09,
  /// 1000000000000.4) keep ~3 more significant digits than when each cell
  /// is converted to double first. Same errors as numbers().
  struct CentredColumn {
    double reference = 0;            ///< the first cell's value (rounded to double)
    std::vector<double> deviations;  ///< cell − reference, one per row
  };
  CentredColumn centred_numbers(std::string_view column_name) const;

  /// 1-based line of the file on which row `row` (0-based) starts.
  std::int64_t line_of_row(std::size_t row) const { return line_of_row_[row]; }
  /// file:line:column of a cell (column 1-based in the message).
  SourceLocation location(std::size_t row, std::size_t column) const;
  /// file:line:column of a column's header cell (line 1 unless blank lines precede it).
  SourceLocation header_location(std::size_t column) const;

 private:
  std::string source_;
  std::vector<std::string> names_;
  std::vector<std::string> cells_;  // row-major, row_count × column_count
  std::vector<std::int64_t> line_of_row_;
  std::int64_t header_line_ = 1;
};

}  // namespace persuade::analysis
