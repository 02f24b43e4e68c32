// Out-of-line parts of gaze_text.hpp: located errors and the full cell parser.
#include "gaze_text.hpp"

#include <fast_float/fast_float.h>
#include <system_error>

#include "persuade/core/error.hpp"

namespace persuade::analysis::detail {

[[noreturn]] void fail_at(std::string_view file, std::int64_t line, const std::string& message) {
  throw InputError(SourceLocation{std::string(file), line, std::nullopt}, message);
}

[[noreturn]] void fail_at(std::string_view file, std::int64_t line, std::int64_t column,
                          const std::string& message) {
  throw InputError(SourceLocation{std::string(file), line, column}, message);
}

CellStatus parse_cell(std::string_view cell, double& value) {
  if (cell.empty()) return CellStatus::empty;
  const char* cell_end = nullptr;
  if (scan_plain_decimal(cell.data(), cell.data() + cell.size(), '\0', value, cell_end) ==
      CellStatus::ok) {
    return CellStatus::ok;
  }
  const char* first = cell.data();
  const char* last = first + cell.size();
  if (*first == '+') ++first;
  const auto result = fast_float::from_chars(first, last, value);
  if (result.ec != std::errc() || result.ptr != last) {
    cell = trim_cell(cell);
    if (cell.empty()) return CellStatus::empty;
    first = cell.data();
    last = first + cell.size();
    if (*first == '+') ++first;
    const auto retry = fast_float::from_chars(first, last, value);
    if (retry.ec != std::errc() || retry.ptr != last) return CellStatus::bad;
  }
  return CellStatus::ok;
}

}  // namespace persuade::analysis::detail
