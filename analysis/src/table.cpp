#include "persuade/analysis/table.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "persuade/core/text.hpp"

namespace persuade::analysis {
namespace {

std::string read_whole_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(SourceLocation{path.string(), {}, {}}, "cannot read file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(SourceLocation{path.string(), {}, {}}, "cannot read file");
  return std::move(buffer).str();
}

// Splits CSV text into records of fields, tracking the line each record
// starts on. Quoted fields may contain the separator, "" and newlines.
class RecordReader {
 public:
  RecordReader(std::string_view text, char separator, const std::string& source)
      : text_(text), separator_(separator), source_(source) {}

  /// Next non-blank record; false at the end of the text.
  bool next(std::vector<std::string>& fields, std::int64_t& start_line) {
    while (pos_ < text_.size()) {
      start_line = line_;
      fields.clear();
      read_record(fields);
      if (!(fields.size() == 1 && text::trim(fields[0]).empty())) return true;
    }
    return false;
  }

 private:
  void read_record(std::vector<std::string>& fields) {
    std::string field;
    bool quoted_field = false;
    while (pos_ < text_.size()) {
      const char c = text_[pos_++];
      if (c == '"' && text::trim(field).empty() && !quoted_field) {
        field.clear();
        read_quoted(field);
        quoted_field = true;
      } else if (c == separator_) {
        fields.push_back(finish(field, quoted_field));
        field.clear();
        quoted_field = false;
      } else if (c == '\n') {
        ++line_;
        break;
      } else if (c != '\r') {
        field += c;
      }
    }
    fields.push_back(finish(field, quoted_field));
  }

  void read_quoted(std::string& field) {
    const std::int64_t opened_on = line_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_++];
      if (c == '"') {
        if (pos_ < text_.size() && text_[pos_] == '"') {
          field += '"';
          ++pos_;
          continue;
        }
        return;
      }
      if (c == '\n') ++line_;
      field += c;
    }
    throw InputError(SourceLocation{source_, opened_on, {}}, "unterminated quoted field");
  }

  static std::string finish(const std::string& field, bool quoted) {
    return quoted ? field : std::string(text::trim(field));
  }

  std::string_view text_;
  char separator_;
  const std::string& source_;
  std::size_t pos_ = 0;
  std::int64_t line_ = 1;
};

char detect_separator(std::string_view text) {
  const std::string_view first_line = text.substr(0, text.find('\n'));
  const bool has_tab = first_line.find('\t') != std::string_view::npos;
  const bool has_comma = first_line.find(',') != std::string_view::npos;
  return has_tab && !has_comma ? '\t' : ',';
}

}  // namespace

DataTable DataTable::read_file(const std::filesystem::path& path) {
  return parse(read_whole_file(path), path.string());
}

DataTable DataTable::parse(std::string_view text, std::string source_name) {
  DataTable table;
  table.source_ = std::move(source_name);
  constexpr std::string_view bom = "\xEF\xBB\xBF";
  if (text.substr(0, bom.size()) == bom) text.remove_prefix(bom.size());
  RecordReader reader(text, detect_separator(text), table.source_);
  std::vector<std::string> fields;
  std::int64_t line = 0;
  if (!reader.next(fields, line)) {
    throw InputError(SourceLocation{table.source_, {}, {}}, "empty file (expected a header line)");
  }
  table.header_line_ = line;
  for (std::size_t c = 0; c < fields.size(); ++c) {
    const SourceLocation where{table.source_, line, static_cast<std::int64_t>(c + 1)};
    if (fields[c].empty()) throw InputError(where, "empty column name in the header");
    if (table.find_column(fields[c])) {
      throw InputError(where, "duplicate column name '" + fields[c] + "'");
    }
    table.names_.push_back(fields[c]);
  }
  while (reader.next(fields, line)) {
    if (fields.size() != table.names_.size()) {
      throw InputError(SourceLocation{table.source_, line, {}},
                       "expected " + std::to_string(table.names_.size()) +
                           " fields as in the header, found " + std::to_string(fields.size()));
    }
    for (auto& f : fields) table.cells_.push_back(std::move(f));
    table.line_of_row_.push_back(line);
  }
  return table;
}

std::optional<std::size_t> DataTable::find_column(std::string_view name) const {
  for (std::size_t c = 0; c < names_.size(); ++c) {
    if (names_[c] == name) return c;
  }
  return std::nullopt;
}

std::size_t DataTable::require_column(std::string_view name) const {
  if (auto c = find_column(name)) return *c;
  std::string hint;
  if (const std::string near = text::nearest(name, names_); !near.empty()) {
    hint = " (did you mean '" + near + "'?)";
  } else {
    hint = " (columns:";
    for (std::size_t c = 0; c < names_.size(); ++c) hint += (c ? ", " : " ") + names_[c];
    hint += ")";
  }
  throw InputError(SourceLocation{source_, header_line_, {}},
                   "no column '" + std::string(name) + "'" + hint);
}

double DataTable::number(std::size_t row, std::size_t column) const {
  const std::string& text = cell(row, column);
  const std::string what = "column '" + names_[column] + "': ";
  if (text.empty()) {
    throw InputError(location(row, column), what + "empty cell where a number is expected");
  }
  const auto value = text::parse_double(text);
  if (!value)
    throw InputError(location(row, column), what + "expected a number, got '" + text + "'");
  if (!std::isfinite(*value)) {
    throw InputError(location(row, column), what + "expected a finite number, got '" + text + "'");
  }
  return *value;
}

std::vector<double> DataTable::numbers(std::string_view column_name) const {
  const std::size_t column = require_column(column_name);
  std::vector<double> out(row_count());
  for (std::size_t r = 0; r < row_count(); ++r) out[r] = number(r, column);
  return out;
}

namespace {
long double parse_extended(std::string_view text) {
  text = text::trim(text);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  long double value = 0;
  std::from_chars(text.data(), text.data() + text.size(), value);
  return value;
}
}  // namespace

DataTable::CentredColumn DataTable::centred_numbers(std::string_view column_name) const {
  const std::size_t column = require_column(column_name);
  CentredColumn out;
  out.deviations.resize(row_count());
  long double reference = 0;
  for (std::size_t r = 0; r < row_count(); ++r) {
    const double checked = number(r, column);  // validates the cell, with its location
    if (r == 0) {
      reference = parse_extended(cell(r, column));
      out.reference = checked;
    }
    out.deviations[r] = static_cast<double>(parse_extended(cell(r, column)) - reference);
  }
  return out;
}

std::vector<std::string> DataTable::texts(std::string_view column_name) const {
  const std::size_t column = require_column(column_name);
  std::vector<std::string> out(row_count());
  for (std::size_t r = 0; r < row_count(); ++r) {
    out[r] = cell(r, column);
    if (out[r].empty()) {
      throw InputError(location(r, column), "column '" + names_[column] + "': empty cell");
    }
  }
  return out;
}

SourceLocation DataTable::location(std::size_t row, std::size_t column) const {
  return SourceLocation{source_, line_of_row_[row], static_cast<std::int64_t>(column + 1)};
}

SourceLocation DataTable::header_location(std::size_t column) const {
  return SourceLocation{source_, header_line_, static_cast<std::int64_t>(column + 1)};
}

}  // namespace persuade::analysis
