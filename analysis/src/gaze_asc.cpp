// The EyeLink ASC gaze reader: sample, MSG, START / SAMPLES and event lines.
#include <cmath>
#include <string>
#include <vector>

#include "gaze_large_file.hpp"
#include "gaze_text.hpp"
#include "persuade/analysis/gaze_io.hpp"
#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"

namespace persuade::analysis {
namespace detail {
namespace {

struct AscLayout {
  bool known = false;
  bool left = false;
  bool right = false;
};

// The RATE the START / SAMPLES lines declare; a file whose blocks declare
// different rates has no single one (its interval is then estimated).
struct AscRate {
  double hz = 0;
  bool conflicting = false;
  double interval_us() const { return hz > 0 && !conflicting ? 1e6 / hz : 0.0; }
};

// Splits on blanks into at most `max` tokens; returns the count.
std::size_t tokenize(std::string_view line, std::string_view* tokens, std::size_t max) {
  std::size_t n = 0;
  const char* p = line.data();
  const char* const end = p + line.size();
  while (n < max) {
    while (p != end && is_blank(*p)) ++p;
    if (p == end) break;
    const char* start = p;
    while (p != end && !is_blank(*p)) ++p;
    tokens[n++] = std::string_view(start, static_cast<std::size_t>(p - start));
  }
  return n;
}

// "." is EyeLink's missing value.
CellStatus parse_asc_value(std::string_view token, double& value) {
  if (token == ".") {
    value = kNaN;
    return CellStatus::empty;
  }
  return parse_cell(token, value);
}

void update_layout(std::string_view line, AscLayout& layout, AscRate& rate) {
  std::string_view tokens[16];
  const std::size_t n = tokenize(line, tokens, 16);
  bool left = false, right = false;
  for (std::size_t i = 1; i < n; ++i) {
    left = left || tokens[i] == "LEFT";
    right = right || tokens[i] == "RIGHT";
    double hz = 0;
    if (tokens[i] == "RATE" && i + 1 < n && parse_cell(tokens[i + 1], hz) == CellStatus::ok &&
        std::isfinite(hz) && hz > 0) {
      if (rate.hz > 0 && hz != rate.hz) rate.conflicting = true;
      rate.hz = hz;
    }
  }
  if (left || right) layout = AscLayout{true, left, right};
}

// "EFIX L start end ...", "ESACC R start end ...", "EBLINK L start end dur".
void parse_asc_event(std::string_view line, std::string_view file, std::int64_t line_no,
                     std::vector<AscEvent>& events) {
  std::string_view tok[4];
  const std::size_t n = tokenize(line, tok, 4);
  AscEvent e;
  e.kind = tok[0] == "EFIX"    ? AscEvent::Kind::fixation
           : tok[0] == "ESACC" ? AscEvent::Kind::saccade
                               : AscEvent::Kind::blink;
  if (n < 4 || (tok[1] != "L" && tok[1] != "R")) {
    fail_at(file, line_no, std::string(tok[0]) + " line: expected '" + std::string(tok[0]) +
                               " L|R start end ...'");
  }
  e.eye = tok[1].front();
  double t[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    if (parse_cell(tok[2 + k], t[k]) != CellStatus::ok || !std::isfinite(t[k]) ||
        !time_in_range(t[k] * 1e3)) {
      fail_at(file, line_no, 3 + k,
              std::string(tok[0]) + " line: expected " + (k == 0 ? "a start" : "an end") +
                  " time, got '" + std::string(tok[2 + k]) + "'");
    }
  }
  if (t[1] < t[0]) fail_at(file, line_no, 4, std::string(tok[0]) + " line: ends before it starts");
  e.start_us = static_cast<TimeUs>(std::llround(t[0] * 1e3));
  e.end_us = static_cast<TimeUs>(std::llround(t[1] * 1e3));
  events.push_back(e);
}

// The screen's pixel extent from DISPLAY_COORDS (preferred) or GAZE_COORDS
// messages: "NAME left top right bottom".
PixelExtent screen_extent(const std::vector<Message>& messages) {
  PixelExtent display, gaze;
  for (const Message& m : messages) {
    const bool is_display = m.text.starts_with("DISPLAY_COORDS");
    if (!is_display && !m.text.starts_with("GAZE_COORDS")) continue;
    std::string_view tok[5];
    if (tokenize(m.text, tok, 5) < 5) continue;
    double c[4];
    bool ok = true;
    for (int k = 0; k < 4; ++k) ok = ok && parse_cell(tok[1 + k], c[k]) == CellStatus::ok;
    if (!ok) continue;
    const auto extent = [](double lo, double hi) {
      if (!(hi - lo > 0 && hi - lo < 1e6)) return 0;  // not a screen (or NaN)
      const long span = std::lround(hi - lo);
      // Inclusive coordinates (0 … 1919); "0 … 1920" is a 1920-wide screen.
      return static_cast<int>(span % 2 == 0 && span > 0 ? span : span + 1);
    };
    PixelExtent e{extent(c[0], c[2]), extent(c[1], c[3])};
    if (e.width <= 0 || e.height <= 0) continue;
    (is_display ? display : gaze) = e;
  }
  return display.width > 0 ? display : gaze;
}

void parse_asc_message(std::string_view line, std::string_view file, std::int64_t line_no,
                       std::vector<Message>& messages) {
  std::string_view rest = line.substr(3);
  while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
  std::size_t i = 0;
  while (i < rest.size() && !is_blank(rest[i])) ++i;
  double t_ms = 0;
  if (parse_cell(rest.substr(0, i), t_ms) != CellStatus::ok || !std::isfinite(t_ms) ||
      !time_in_range(t_ms * 1e3)) {
    fail_at(file, line_no, 2,
            "MSG line: expected a timestamp, got '" + std::string(rest.substr(0, i)) + "'");
  }
  rest.remove_prefix(i);
  while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
  // Data Viewer convention: a message that starts with an integer followed
  // by more text carries an offset; the event happened at time - offset.
  std::size_t j = 0;
  while (j < rest.size() && !is_blank(rest[j])) ++j;
  if (j < rest.size()) {
    if (auto offset = text::parse_int(rest.substr(0, j))) {
      t_ms -= static_cast<double>(*offset);
      rest.remove_prefix(j);
      while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
    }
  }
  if (!time_in_range(t_ms * 1e3))  // the offset moved it out of range
    fail_at(file, line_no, 2, "MSG line: time out of range");
  const auto t_us = static_cast<TimeUs>(std::llround(t_ms * 1e3));
  messages.push_back(Message{t_us, t_us, std::string(rest)});
}

}  // namespace

GazeRecording parse_asc(std::string_view text, std::string_view file,
                        const GazeReadOptions& options) {
  GazeRecording rec;
  rec.format = GazeFormat::asc;
  GazeTrace& tr = rec.trace;
  reserve_for(tr, text);
  AscLayout layout;
  AscRate rate;
  TimeOrderCheck order;
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  std::string used_eye;
  while (pos < text.size()) {
    const std::string_view line = next_line(text, pos);
    ++line_no;
    if (line.empty()) continue;
    const char first = line.front();
    if (first >= '0' && first <= '9') {
      std::string_view tok[8];
      const std::size_t n = tokenize(line, tok, 8);
      // Binocular unless the file said otherwise; without a layout line,
      // infer from the token count (time + 3 values per eye).
      bool binocular = layout.known ? (layout.left && layout.right) : n >= 7;
      const std::size_t needed = binocular ? 7 : 4;
      if (n < needed) {
        fail_at(file, line_no, static_cast<std::int64_t>(n) + 1,
                "sample line has " + std::to_string(n) + " fields, expected at least " +
                    std::to_string(needed) + (binocular ? " (binocular)" : " (monocular)"));
      }
      double v[7] = {kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
      for (std::size_t k = 0; k < needed; ++k) {
        if (parse_asc_value(tok[k], v[k]) == CellStatus::bad ||
            (k == 0 && !(std::isfinite(v[0]) && time_in_range(v[0] * 1e3)))) {
          fail_at(file, line_no, static_cast<std::int64_t>(k) + 1,
                  std::string(k == 0 ? "sample time" : "sample value") +
                      ": expected a number or '.', got '" + std::string(tok[k]) + "'");
        }
      }
      const auto t_us = static_cast<TimeUs>(std::llround(v[0] * 1e3));
      order.check(t_us, tok[0], file, line_no, 1, "time");
      double x = v[1], y = v[2], pupil = v[3];
      if (binocular) {
        const bool left_ok = usable(v[1], v[2], 1.0);
        const bool right_ok = usable(v[4], v[5], 1.0);
        AscEye eye = options.eye == AscEye::automatic ? AscEye::left : options.eye;
        if (eye == AscEye::right) {
          x = v[4], y = v[5], pupil = v[6];
          used_eye = "right";
        } else if (eye == AscEye::average) {
          used_eye = "average";
          if (left_ok && right_ok) {
            x = 0.5 * (v[1] + v[4]), y = 0.5 * (v[2] + v[5]), pupil = 0.5 * (v[3] + v[6]);
          } else if (right_ok) {
            x = v[4], y = v[5], pupil = v[6];
          }
        } else {
          used_eye = "left";
        }
      } else {
        const std::string recorded = layout.known ? (layout.left ? "left" : "right") : "";
        if (!recorded.empty() && ((options.eye == AscEye::left && recorded != "left") ||
                                  (options.eye == AscEye::right && recorded != "right"))) {
          fail_at(file, line_no,
                  "the recording has only the " + recorded + " eye here, but the " +
                      (options.eye == AscEye::left ? "left" : "right") + " eye was requested");
        }
        used_eye = recorded.empty() ? "monocular" : recorded;
      }
      const bool ok = usable(x, y, 1.0);
      tr.time_us.push_back(t_us);
      tr.x_px.push_back(ok ? x : kNaN);
      tr.y_px.push_back(ok ? y : kNaN);
      tr.pupil.push_back(pupil);
      tr.valid.push_back(ok ? 1 : 0);
    } else if (line.starts_with("MSG") && line.size() > 3 && is_blank(line[3])) {
      parse_asc_message(line, file, line_no, rec.messages);
    } else if (line.starts_with("START") || line.starts_with("SAMPLES")) {
      update_layout(line, layout, rate);
    } else if ((line.starts_with("EFIX") || line.starts_with("ESACC") ||
                line.starts_with("EBLINK")) &&
               line.find_first_of(" \t") == (line[1] == 'F' ? 4u : line[1] == 'S' ? 5u : 6u)) {
      parse_asc_event(line, file, line_no, rec.events);
    }
  }
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    throw InputError(SourceLocation{std::string(file), {}, {}}, "empty file");
  }
  if (tr.size() == 0)
    throw InputError(SourceLocation{std::string(file), {}, {}}, "no sample lines in the ASC file");
  rec.eye = used_eye;
  tr.declared_interval_us = rate.interval_us();
  rec.screen = screen_extent(rec.messages);
  return rec;
}

}  // namespace detail

AscEye parse_asc_eye(std::string_view name) {
  if (name == "auto") return AscEye::automatic;
  if (name == "left") return AscEye::left;
  if (name == "right") return AscEye::right;
  if (name == "average") return AscEye::average;
  throw InputError("unknown eye '" + std::string(name) + "' (choose auto, left, right or average)");
}

}  // namespace persuade::analysis
