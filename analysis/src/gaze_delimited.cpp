// The delimited-text gaze reader (TSV / CSV with a header line) and its column mapping.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>

#include "gaze_large_file.hpp"
#include "gaze_text.hpp"
#include "persuade/analysis/gaze_io.hpp"
#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"

namespace persuade::analysis {
namespace detail {
namespace {

double time_scale_to_us(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::s:
      return 1e6;
    case TimeUnit::ms:
      return 1e3;
    case TimeUnit::us:
      return 1.0;
  }
  return 1.0;
}

std::string_view unit_name(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::s:
      return "s";
    case TimeUnit::ms:
      return "ms";
    case TimeUnit::us:
      return "us";
  }
  return "ms";
}

enum Role : int { kTime = 0, kX = 1, kY = 2, kPupil = 3, kValid = 4, kRoleCount = 5 };

struct ResolvedColumns {
  int index[kRoleCount] = {-1, -1, -1, -1, -1};  // 0-based field index per role
  std::string name[kRoleCount];
  double time_scale_us = 1e3;
  int last_needed = 0;
};

std::string list_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

ResolvedColumns resolve_columns(const std::vector<std::string>& header,
                                const std::optional<ColumnMapping>& mapping, std::string_view file,
                                std::int64_t header_line) {
  const auto find = [&](std::string_view name) -> int {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  };
  std::vector<std::string> claimed;
  if (mapping) {
    claimed = {mapping->time, mapping->x, mapping->y, mapping->pupil, mapping->valid};
  } else {
    claimed = {"time_ms", "time_us", "x_px", "y_px", "pupil", "valid"};
  }
  const auto missing = [&](const std::string& what, const std::string& wanted) {
    std::string msg = "missing column " + what + " (header has: " + list_names(header) + ")";
    // Suggest only columns that no other quantity claims.
    std::vector<std::string> unclaimed;
    for (const auto& h : header) {
      if (std::find(claimed.begin(), claimed.end(), h) == claimed.end()) unclaimed.push_back(h);
    }
    const std::string hint = text::nearest(wanted, unclaimed);
    if (!hint.empty()) msg += "; did you mean '" + hint + "'?";
    fail_at(file, header_line, msg);
  };
  ResolvedColumns r;
  if (mapping) {
    const std::string* names[kRoleCount] = {&mapping->time, &mapping->x, &mapping->y,
                                            &mapping->pupil, &mapping->valid};
    static constexpr const char* kRoleNames[kRoleCount] = {"time", "x", "y", "pupil", "valid"};
    for (int role = 0; role < kRoleCount; ++role) {
      if (names[role]->empty()) continue;
      r.index[role] = find(*names[role]);
      r.name[role] = *names[role];
      if (r.index[role] < 0) {
        missing("'" + *names[role] + "' (mapped to " + kRoleNames[role] + ")", *names[role]);
      }
    }
    r.time_scale_us = time_scale_to_us(mapping->time_unit);
  } else {
    r.index[kTime] = find("time_ms");
    r.name[kTime] = "time_ms";
    r.time_scale_us = 1e3;
    if (r.index[kTime] < 0) {
      r.index[kTime] = find("time_us");
      r.name[kTime] = "time_us";
      r.time_scale_us = 1.0;
    }
    if (r.index[kTime] < 0) missing("'time_ms' or 'time_us'", "time_ms");
    static constexpr const char* kNames[kRoleCount] = {"", "x_px", "y_px", "pupil", "valid"};
    for (int role = kX; role < kRoleCount; ++role) {
      r.index[role] = find(kNames[role]);
      r.name[role] = kNames[role];
      if (r.index[role] < 0 && role <= kY) {
        missing(std::string("'") + kNames[role] + "'", kNames[role]);
      }
    }
  }
  for (int role = 0; role < kRoleCount; ++role)
    r.last_needed = std::max(r.last_needed, r.index[role]);
  return r;
}

char sniff_delimiter(std::string_view header_line, std::string_view file, std::int64_t line) {
  if (header_line.find('\t') != std::string_view::npos) return '\t';
  if (header_line.find(',') != std::string_view::npos) return ',';
  if (header_line.find(';') != std::string_view::npos) return ';';
  fail_at(file, line,
          "header has no tab, ',' or ';' separators: '" + std::string(header_line) + "'");
}

// Where parse_rows puts the samples: appended to a trace, or written in
// place into columns sized beforehand (the parallel parse).
struct AppendSink {
  GazeTrace& tr;
  void add(TimeUs t_us, double x, double y, double pupil, bool ok) {
    tr.time_us.push_back(t_us);
    tr.x_px.push_back(ok ? x : kNaN);
    tr.y_px.push_back(ok ? y : kNaN);
    tr.pupil.push_back(pupil);
    tr.valid.push_back(ok ? 1 : 0);
  }
};
struct InPlaceSink {
  TimeUs* time_us;
  double* x_px;
  double* y_px;
  double* pupil;
  std::uint8_t* valid;
  std::size_t count = 0;  // samples written; the caller sized the columns by lines
  void add(TimeUs t_us, double x, double y, double pupil_value, bool ok) {
    time_us[count] = t_us;
    x_px[count] = ok ? x : kNaN;
    y_px[count] = ok ? y : kNaN;
    pupil[count] = pupil_value;
    valid[count] = ok ? 1 : 0;
    ++count;
  }
};

// Parses the sample lines of text[pos, text.size()) into `sink`; line_no
// is the number of the line before `pos`. text must end at a line end (or
// at the end of the file).
template <class Sink>
void parse_rows(std::string_view text, std::size_t pos, std::int64_t line_no, std::string_view file,
                char delim, const ResolvedColumns& cols, Sink& sink) {
  TimeOrderCheck order;
  // role_of[field] = role, or -1 for ignored fields.
  std::vector<int> role_of(static_cast<std::size_t>(cols.last_needed) + 1, -1);
  for (int role = 0; role < kRoleCount; ++role) {
    if (cols.index[role] >= 0) role_of[static_cast<std::size_t>(cols.index[role])] = role;
  }
  std::string_view cell_text[kRoleCount];
  const char* const text_end = text.data() + text.size();
  while (pos < text.size()) {
    ++line_no;
    // Fast path: cells are scanned straight from the buffer up to '\n'; a
    // line that may be blank or a comment is cut out first.
    const char* p = text.data() + pos;
    const char* end = text_end;
    const bool cut_line = *p == '#' || *p == '\n' || *p == '\r' || *p == ' ' || *p == '\t';
    if (cut_line) {
      const std::string_view line = next_line(text, pos);
      if (line.empty() || skippable(line)) continue;
      p = line.data();
      end = p + line.size();
    }
    double value[kRoleCount] = {kNaN, kNaN, kNaN, kNaN, kNaN};
    int field = 0;
    for (;; ++field) {
      const int role = role_of[static_cast<std::size_t>(field)];
      const char* cell_end = p;
      if (role >= 0) {
        CellStatus status = scan_plain_decimal(p, end, delim, value[role], cell_end);
        const std::string_view cell(p, static_cast<std::size_t>(cell_end - p));
        cell_text[role] = cell;
        if (status != CellStatus::ok) status = parse_cell(cell, value[role]);
        if (status == CellStatus::bad) {
          fail_at(file, line_no, field + 1,
                  "column '" + cols.name[role] + "': expected a number, got '" +
                      std::string(trim_cell(cell)) + "'");
        }
        if (status == CellStatus::empty) value[role] = kNaN;
        if (role == kTime && status == CellStatus::empty) {
          fail_at(file, line_no, field + 1, "column '" + cols.name[role] + "': empty time");
        }
      } else {
        while (cell_end != end && *cell_end != delim && *cell_end != '\n') ++cell_end;
      }
      if (field == cols.last_needed) {
        if (!cut_line) {
          // The last line may end without '\n': never look past the text
          // (a memory-mapped file may end exactly at a page boundary).
          const void* nl =
              cell_end == text_end ? nullptr
              : *cell_end == '\n'
                  ? cell_end
                  : std::memchr(cell_end, '\n', static_cast<std::size_t>(text_end - cell_end));
          pos = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - text.data()) + 1
                   : text.size();
        }
        break;
      }
      if (cell_end == end || *cell_end == '\n') {
        // Name the first needed column the line does not reach.
        int missing_field = cols.last_needed;
        for (int r = 0; r < kRoleCount; ++r) {
          if (cols.index[r] > field) missing_field = std::min(missing_field, cols.index[r]);
        }
        const int missing_role = role_of[static_cast<std::size_t>(missing_field)];
        fail_at(file, line_no, missing_field + 1,
                "line has " + std::to_string(field + 1) + " cells, column '" +
                    cols.name[missing_role] + "' is missing");
      }
      p = cell_end + 1;
    }
    const double t = value[kTime];
    if (!std::isfinite(t)) {
      fail_at(file, line_no, cols.index[kTime] + 1,
              "column '" + cols.name[kTime] + "': time must be finite, got '" +
                  std::string(trim_cell(cell_text[kTime])) + "'");
    }
    if (!time_in_range(t * cols.time_scale_us)) {
      fail_at(file, line_no, cols.index[kTime] + 1,
              "column '" + cols.name[kTime] + "': time out of range, got '" +
                  std::string(trim_cell(cell_text[kTime])) + "'");
    }
    const auto t_us = static_cast<TimeUs>(std::llround(t * cols.time_scale_us));
    order.check(t_us, trim_cell(cell_text[kTime]), file, line_no, cols.index[kTime] + 1,
                cols.name[kTime]);
    sink.add(t_us, value[kX], value[kY], value[kPupil],
             usable(value[kX], value[kY], value[kValid]));
  }
}

// Parses the chunks (see line_aligned_chunks) on one thread each, straight
// into their place in `tr`: the columns are first sized (in parallel) by
// the chunks' line counts, an upper bound of their samples, and closed up
// afterwards where comment or blank lines left gaps. No sample is copied
// and every page is touched once - on this kind of input the page faults
// cost as much as the parsing. Lines are independent except for the
// timestamp order, checked inside each chunk and then across the joins. An
// error in chunk 0 is the file's first error and is thrown. Returns false,
// with `tr` in an unspecified state, when a later chunk failed or the
// order breaks at a join (line numbers there are only known to a serial
// pass, so the caller then parses serially and reports the error exactly
// as it would have) or when no thread could be started.
bool parse_rows_in_parallel(std::string_view text, const std::vector<std::size_t>& bounds,
                            std::int64_t line_no, std::string_view file, char delim,
                            const ResolvedColumns& cols, GazeTrace& tr) {
  const std::size_t chunks = bounds.size() - 1;
  std::vector<std::size_t> base(chunks + 1, 0);
  if (!run_on_threads(chunks, [&](std::size_t k) {
        base[k + 1] = count_lines(text, bounds[k], bounds[k + 1]);
      })) {
    return false;
  }
  for (std::size_t k = 0; k < chunks; ++k) base[k + 1] += base[k];
  const std::size_t lines = base[chunks];
  // Sizing a column touches (and page-faults) all of it: one column per thread.
  const auto size_column = [&](std::size_t c) {
    const auto size = [&](auto& column) {
      column.reserve(lines);
      advise_huge_pages(column);
      column.resize(lines);
    };
    switch (c) {
      case 0:
        return size(tr.time_us);
      case 1:
        return size(tr.x_px);
      case 2:
        return size(tr.y_px);
      case 3:
        return size(tr.pupil);
      default:
        return size(tr.valid);
    }
  };
  if (!run_on_threads(chunks, [&](std::size_t k) {
        for (std::size_t c = k; c < 5; c += chunks) size_column(c);
      })) {
    return false;
  }
  std::vector<std::size_t> written(chunks, 0);
  std::vector<char> failed(chunks, 0);
  std::exception_ptr first_error;
  const bool ran = run_on_threads(chunks, [&](std::size_t k) {
    const std::size_t at = base[k];
    InPlaceSink sink{tr.time_us.data() + at, tr.x_px.data() + at, tr.y_px.data() + at,
                     tr.pupil.data() + at, tr.valid.data() + at};
    try {
      parse_rows(text.substr(0, bounds[k + 1]), bounds[k], k == 0 ? line_no : 0, file, delim, cols,
                 sink);
    } catch (...) {
      failed[k] = 1;
      if (k == 0) first_error = std::current_exception();
    }
    written[k] = sink.count;
  });
  if (!ran) return false;
  if (first_error) std::rethrow_exception(first_error);
  std::size_t end = written[0];
  TimeUs last_us = end > 0 ? tr.time_us[end - 1] : std::numeric_limits<TimeUs>::min();
  for (std::size_t k = 1; k < chunks; ++k) {
    if (failed[k]) return false;
    const std::size_t n = written[k];
    if (n == 0) continue;
    if (tr.time_us[base[k]] <= last_us) return false;
    last_us = tr.time_us[base[k] + n - 1];
    if (end != base[k]) {
      const auto close_up = [&](auto& column) {
        std::copy(column.begin() + static_cast<std::ptrdiff_t>(base[k]),
                  column.begin() + static_cast<std::ptrdiff_t>(base[k] + n),
                  column.begin() + static_cast<std::ptrdiff_t>(end));
      };
      close_up(tr.time_us);
      close_up(tr.x_px);
      close_up(tr.y_px);
      close_up(tr.pupil);
      close_up(tr.valid);
    }
    end += n;
  }
  tr.time_us.resize(end);
  tr.x_px.resize(end);
  tr.y_px.resize(end);
  tr.pupil.resize(end);
  tr.valid.resize(end);
  return true;
}

}  // namespace

GazeRecording parse_delimited(std::string_view text, std::string_view file,
                              const GazeReadOptions& options) {
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  if (text.size() >= 3 && std::memcmp(text.data(), "\xEF\xBB\xBF", 3) == 0) pos = 3;
  std::string_view header_text;
  while (pos < text.size()) {
    header_text = next_line(text, pos);
    ++line_no;
    if (!skippable(header_text)) break;
    header_text = {};
  }
  if (header_text.empty())
    throw InputError(SourceLocation{std::string(file), {}, {}}, "empty file (no header line)");
  const std::int64_t header_line = line_no;
  const char delim = sniff_delimiter(header_text, file, header_line);
  std::vector<std::string> header;
  for (auto name : text::split(header_text, delim))
    header.emplace_back(trim_cell(text::trim(name)));
  const ResolvedColumns cols = resolve_columns(header, options.columns, file, header_line);

  GazeRecording rec;
  rec.format = delim == '\t' ? GazeFormat::tsv : GazeFormat::csv;
  GazeTrace& tr = rec.trace;
  const std::vector<std::size_t> chunks = line_aligned_chunks(text, pos);
  if (chunks.size() <= 2 || !parse_rows_in_parallel(text, chunks, line_no, file, delim, cols, tr)) {
    // Small input, or a problem after the first chunk: this pass reports
    // it with its line number.
    tr = GazeTrace{};
    reserve_for(tr, text.substr(pos));
    AppendSink sink{tr};
    parse_rows(text, pos, line_no, file, delim, cols, sink);
  }
  if (tr.size() == 0) {
    fail_at(file, header_line, "no samples after the header");
  }
  return rec;
}

}  // namespace detail

ColumnMapping ColumnMapping::parse(std::string_view spec) {
  ColumnMapping m;
  const std::string what = "column mapping '" + std::string(spec) + "'";
  for (auto part : text::split(spec, ',')) {
    part = text::trim(part);
    const auto eq = part.find('=');
    if (eq == std::string_view::npos || eq == 0 || eq + 1 == part.size()) {
      throw InputError(what + ": expected KEY=COLUMN, got '" + std::string(part) +
                       "' (keys: time, x, y, pupil, valid)");
    }
    const auto key = text::trim(part.substr(0, eq));
    std::string_view column = text::trim(part.substr(eq + 1));
    if (key == "time") {
      const auto colon = column.rfind(':');
      if (colon != std::string_view::npos) {
        const auto unit = column.substr(colon + 1);
        if (unit == "s")
          m.time_unit = TimeUnit::s;
        else if (unit == "ms")
          m.time_unit = TimeUnit::ms;
        else if (unit == "us")
          m.time_unit = TimeUnit::us;
        else
          throw InputError(what + ": unknown time unit '" + std::string(unit) +
                           "' (choose s, ms or us)");
        column = column.substr(0, colon);
      }
      m.time = std::string(column);
    } else if (key == "x") {
      m.x = std::string(column);
    } else if (key == "y") {
      m.y = std::string(column);
    } else if (key == "pupil") {
      m.pupil = std::string(column);
    } else if (key == "valid") {
      m.valid = std::string(column);
    } else {
      throw InputError(what + ": unknown key '" + std::string(key) +
                       "' (keys: time, x, y, pupil, valid)");
    }
  }
  for (const auto& [name, key] : {std::pair{&m.time, "time"}, {&m.x, "x"}, {&m.y, "y"}}) {
    if (name->empty()) throw InputError(what + ": '" + key + "=COLUMN' is required");
  }
  return m;
}

std::string ColumnMapping::to_string() const {
  std::string out =
      "time=" + time + ":" + std::string(detail::unit_name(time_unit)) + ",x=" + x + ",y=" + y;
  if (!pupil.empty()) out += ",pupil=" + pupil;
  if (!valid.empty()) out += ",valid=" + valid;
  return out;
}

}  // namespace persuade::analysis
