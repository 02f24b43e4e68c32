#pragma once
// Scanning gaze text, shared by the delimited and EyeLink ASC readers:
// errors with a location, cells, lines, timestamp order and sample validity.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "persuade/analysis/gaze_io.hpp"

namespace persuade::analysis::detail {

[[noreturn]] void fail_at(std::string_view file, std::int64_t line, const std::string& message);
[[noreturn]] void fail_at(std::string_view file, std::int64_t line, std::int64_t column,
                          const std::string& message);

// Beyond +-2^62 us (146,000 years) a timestamp is a corrupt cell; llround
// of a value outside int64 is undefined, and later differences overflow.
constexpr double kMaxTimeUs = 4.611686018427388e18;

inline bool time_in_range(double time_us) {
  return std::abs(time_us) <= kMaxTimeUs;
}

inline bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

inline std::string_view trim_cell(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.remove_suffix(1);
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
  return s;
}

// Parses a whole cell as a double. Empty cells are reported separately so
// that callers can decide what an empty cell means.
enum class CellStatus { ok, empty, bad };

// Plain decimals ("-123.45", "16667") with at most 15 significant digits:
// mantissa and power of ten are exact doubles, so one division gives the
// correctly rounded value (Clinger's fast path) - the same result as
// fast_float, without its general machinery; anything else (exponents, nan,
// long numbers, junk) goes to fast_float. The scan also finds the end of the
// cell at `p` (one pass over the bytes). Returns ok with cell_end at the delimiter, '\n' or end;
// otherwise `bad` with cell_end still at the cell's end, for the full parser.
inline CellStatus scan_plain_decimal(const char* p, const char* end, char delim, double& value,
                                     const char*& cell_end) {
  static constexpr double kPow10[] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
  const char* q = p;
  const bool negative = q != end && *q == '-';
  if (negative) ++q;
  std::uint64_t mantissa = 0;
  int digits = 0, fraction_digits = 0;
  bool seen_point = false;
  for (; q != end; ++q) {
    const auto d = static_cast<unsigned>(*q - '0');
    if (d < 10) {
      mantissa = mantissa * 10 + d;
      ++digits;
      fraction_digits += seen_point ? 1 : 0;
    } else if (*q == '.' && !seen_point) {
      seen_point = true;
    } else {
      break;
    }
  }
  if (q == end || *q == delim || *q == '\n') {
    cell_end = q;
    if (digits > 0 && digits <= 15) {
      const double magnitude = static_cast<double>(mantissa) / kPow10[fraction_digits];
      value = negative ? -magnitude : magnitude;
      return CellStatus::ok;
    }
    return CellStatus::bad;
  }
  while (q != end && *q != delim && *q != '\n') ++q;
  cell_end = q;
  return CellStatus::bad;
}

CellStatus parse_cell(std::string_view cell, double& value);

// Returns the next line (without '\n') and advances `pos`.
inline std::string_view next_line(std::string_view text, std::size_t& pos) {
  const char* begin = text.data() + pos;
  const char* end = text.data() + text.size();
  const void* nl = std::memchr(begin, '\n', static_cast<std::size_t>(end - begin));
  const char* stop = nl ? static_cast<const char*>(nl) : end;
  pos = static_cast<std::size_t>(stop - text.data()) + (nl ? 1 : 0);
  std::string_view line(begin, static_cast<std::size_t>(stop - begin));
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

inline bool skippable(std::string_view line) {
  for (char c : line) {
    if (c == '#') return true;
    if (!is_blank(c)) return false;
  }
  return true;
}

// Rejects a timestamp that does not increase; the message names both lines.
struct TimeOrderCheck {
  TimeUs previous_us = 0;
  std::int64_t previous_line = 0;
  std::string_view previous_text;
  bool have_previous = false;

  void check(TimeUs t_us, std::string_view text, std::string_view file, std::int64_t line,
             std::int64_t column, std::string_view column_name) {
    if (have_previous && t_us <= previous_us) {
      fail_at(
          file, line, column,
          std::string(t_us == previous_us ? "duplicate timestamp: " : "timestamp out of order: ") +
              std::string(column_name) + " " + std::string(text) +
              " is not after the previous sample's " + std::string(previous_text) + " (line " +
              std::to_string(previous_line) + ")");
    }
    previous_us = t_us;
    previous_line = line;
    previous_text = text;
    have_previous = true;
  }
};

// A sample is usable when both coordinates are finite, not the (0,0)
// track-loss code, and the validity column (if any) does not say 0.
inline bool usable(double x, double y, double valid_flag) {
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  if (x == 0.0 && y == 0.0) return false;
  return !(valid_flag == 0.0);
}

// The two readers behind parse_gaze_text.
GazeRecording parse_delimited(std::string_view text, std::string_view file,
                              const GazeReadOptions& options);
GazeRecording parse_asc(std::string_view text, std::string_view file,
                        const GazeReadOptions& options);

}  // namespace persuade::analysis::detail
