#include "persuade/tracker/recording.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"

namespace persuade::tracker {
namespace {

void append_number(std::string& line, double v) {
  if (std::isnan(v)) {
    line += "nan";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  line.append(buf, r.ptr);
}

void append_int(std::string& line, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  line.append(buf, r.ptr);
}

std::string signed_text(const IscanFormat& f) {
  if (f.signed_mask == 0) return "none";
  std::string s;
  for (std::size_t i = 0; i < f.word_count(); ++i) {
    if (f.is_signed(i)) s += (s.empty() ? "" : ",") + std::to_string(i);
  }
  return s;
}

}  // namespace

TsvRecordingWriter::TsvRecordingWriter(std::ostream& out, const RecordingHeader& header)
    : out_(out), word_count_(header.format.word_count()) {
  out_ << "# persuade tracker recording v1\n";
  out_ << "# uri\t" << header.uri << '\n';
  out_ << "# rate_hz\t" << header.rate_hz << '\n';
  out_ << "# words\t" << format_words(header.format) << '\n';
  out_ << "# signed\t" << signed_text(header.format) << '\n';
  if (!header.calibration_json.empty())
    out_ << "# calibration\t" << header.calibration_json << '\n';
  out_ << "index\tdevice_time_us\thost_time_us";
  for (std::size_t i = 0; i < word_count_; ++i) out_ << "\tw" << i;
  out_ << "\traw_x\traw_y\tpupil\tx_px\ty_px\tflags\n";
}

void TsvRecordingWriter::write(const TrackerSample& s) {
  line_.clear();
  append_int(line_, s.gaze.index);
  line_ += '\t';
  append_int(line_, s.gaze.device_time_us);
  line_ += '\t';
  append_int(line_, s.gaze.host_time_us);
  for (std::size_t i = 0; i < word_count_; ++i) {
    line_ += '\t';
    append_int(line_, s.words[i]);
  }
  for (double v : {s.gaze.raw_x, s.gaze.raw_y, s.gaze.pupil, s.gaze.x_px, s.gaze.y_px}) {
    line_ += '\t';
    append_number(line_, v);
  }
  line_ += '\t';
  append_int(line_, s.gaze.flags);
  line_ += '\n';
  out_ << line_;
}

void TsvRecordingWriter::write(const Message& m) {
  out_ << "# message\t" << m.device_time_us << '\t' << m.host_time_us << '\t' << m.text << '\n';
}

TsvRecording read_tsv_recording(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(SourceLocation{file.string(), {}, {}}, "cannot open recording");
  TsvRecording rec;
  std::string line, words = "x,y,pupil", signedness = "none";
  std::int64_t line_number = 0;
  bool have_columns = false;
  std::size_t expected_fields = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto fields = text::split(line, '\t');
    const SourceLocation where{file.string(), line_number, {}};
    if (line[0] == '#') {
      const auto key = text::trim(std::string_view(fields[0]).substr(1));
      if (fields.size() < 2) continue;
      if (key == "uri") rec.header.uri = std::string(fields[1]);
      if (key == "rate_hz") rec.header.rate_hz = text::require_double(fields[1], "rate_hz");
      if (key == "words") words = std::string(fields[1]);
      if (key == "signed") signedness = std::string(fields[1]);
      if (key == "calibration") rec.header.calibration_json = std::string(fields[1]);
      if (key == "message" && fields.size() >= 4) {
        rec.messages.push_back({text::require_int(fields[1], "message device_time_us"),
                                text::require_int(fields[2], "message host_time_us"),
                                std::string(fields[3])});
      }
      continue;
    }
    if (!have_columns) {
      try {
        rec.header.format = parse_iscan_format(words, signedness);
      } catch (const InputError& e) {
        throw InputError(where, e.message());
      }
      expected_fields = 3 + rec.header.format.word_count() + 6;
      if (fields.size() != expected_fields || fields[0] != "index") {
        throw InputError(where, "expected the column header 'index device_time_us ...' with " +
                                    std::to_string(expected_fields) + " columns");
      }
      have_columns = true;
      continue;
    }
    if (fields.size() != expected_fields) {
      throw InputError(where, "expected " + std::to_string(expected_fields) + " fields, got " +
                                  std::to_string(fields.size()));
    }
    TrackerSample s;
    auto integer = [&](std::size_t col, const char* what) {
      const auto v = text::parse_int(fields[col]);
      if (!v) {
        throw InputError(
            SourceLocation{file.string(), line_number, static_cast<std::int64_t>(col + 1)},
            std::string(what) + ": expected an integer, got '" + std::string(fields[col]) + "'");
      }
      return *v;
    };
    auto number = [&](std::size_t col, const char* what) {
      const auto v = text::parse_double(fields[col]);
      if (!v) {
        throw InputError(
            SourceLocation{file.string(), line_number, static_cast<std::int64_t>(col + 1)},
            std::string(what) + ": expected a number, got '" + std::string(fields[col]) + "'");
      }
      return *v;
    };
    s.gaze.index = integer(0, "index");
    s.gaze.device_time_us = integer(1, "device_time_us");
    s.gaze.host_time_us = integer(2, "host_time_us");
    const std::size_t n = rec.header.format.word_count();
    s.word_count = static_cast<std::uint8_t>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto w = integer(3 + i, "word");
      if (w < 0 || w > 65535) {
        throw InputError(
            SourceLocation{file.string(), line_number, static_cast<std::int64_t>(4 + i)},
            "word: " + std::to_string(w) + " is outside 0..65535");
      }
      s.words[i] = static_cast<std::uint16_t>(w);
    }
    s.gaze.raw_x = number(3 + n, "raw_x");
    s.gaze.raw_y = number(4 + n, "raw_y");
    s.gaze.pupil = number(5 + n, "pupil");
    s.gaze.x_px = number(6 + n, "x_px");
    s.gaze.y_px = number(7 + n, "y_px");
    s.gaze.flags = static_cast<std::uint32_t>(integer(8 + n, "flags"));
    s.gaze.confidence = rec.header.format.confidence(std::span(s.words.data(), n));
    if (!rec.samples.empty() && s.gaze.device_time_us < rec.samples.back().gaze.device_time_us) {
      throw InputError(SourceLocation{file.string(), line_number, 2},
                       "device_time_us goes backwards");
    }
    rec.samples.push_back(s);
  }
  if (!have_columns) {
    throw InputError(SourceLocation{file.string(), line_number, {}},
                     "not a persuade tracker recording (no column header)");
  }
  return rec;
}

}  // namespace persuade::tracker
