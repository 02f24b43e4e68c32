#include "persuade/tracker/iscan_protocol.hpp"

#include <cmath>
#include <limits>

#include "persuade/core/error.hpp"

namespace persuade::tracker {

WordRole parse_word_role(std::string_view name) {
  if (name == "x") return WordRole::x;
  if (name == "y") return WordRole::y;
  if (name == "pupil") return WordRole::pupil;
  if (name == "seq" || name == "sequence") return WordRole::sequence;
  if (name == "other" || name == "-") return WordRole::other;
  if (name == "confidence") return WordRole::confidence;
  throw InputError("words: unknown word meaning '" + std::string(name) +
                   "' (expected x, y, pupil, seq, confidence or other)");
}

std::string_view word_role_name(WordRole role) {
  switch (role) {
    case WordRole::x:
      return "x";
    case WordRole::y:
      return "y";
    case WordRole::pupil:
      return "pupil";
    case WordRole::sequence:
      return "seq";
    case WordRole::other:
      return "other";
    case WordRole::confidence:
      return "confidence";
  }
  return "other";
}

int IscanFormat::word_of(WordRole role) const {
  for (std::size_t i = 0; i < roles.size(); ++i) {
    if (roles[i] == role) return static_cast<int>(i);
  }
  return -1;
}

double IscanFormat::confidence(std::span<const std::uint16_t> words) const {
  const int w = word_of(WordRole::confidence);
  if (w < 0 || static_cast<std::size_t>(w) >= words.size()) return std::numeric_limits<double>::quiet_NaN();
  return value(static_cast<std::size_t>(w), words[static_cast<std::size_t>(w)]) / 100.0;
}

double IscanFormat::value(std::size_t word, std::uint16_t raw) const {
  if (is_signed(word)) return static_cast<std::int16_t>(raw) / 10.0;
  return raw / 10.0;
}

void IscanFormat::validate() const {
  if (roles.empty() || roles.size() > kIscanMaxWords) {
    throw InputError("words: an ISCAN record has 1 to 6 words, got " +
                     std::to_string(roles.size()));
  }
}

IscanParser::IscanParser(std::size_t word_count)
    : word_count_(word_count), record_bytes_(2 + 2 * word_count) {
  if (word_count == 0 || word_count > kIscanMaxWords) {
    throw InputError("words: an ISCAN record has 1 to 6 words, got " + std::to_string(word_count));
  }
}

void IscanParser::reset() {
  if (size_ >= 2) ++counters_.short_records;
  size_ = 0;
  in_garbage_run_ = false;
}

void append_iscan_record(std::span<const std::uint16_t> words, std::vector<std::uint8_t>& out) {
  out.push_back(kIscanHeaderByte);
  out.push_back(kIscanHeaderByte);
  for (std::uint16_t w : words) {
    out.push_back(static_cast<std::uint8_t>(w & 0xffu));
    out.push_back(static_cast<std::uint8_t>(w >> 8));
  }
}

std::uint16_t encode_iscan_word(double value, bool is_signed) {
  const double scaled = std::nearbyint(value * 10.0);
  std::uint16_t raw = 0;
  if (is_signed) {
    const double clamped = std::fmin(std::fmax(scaled, -32768.0), 32767.0);
    raw = static_cast<std::uint16_t>(static_cast<std::int16_t>(clamped));
  } else {
    const double clamped = std::fmin(std::fmax(scaled, 0.0), 65535.0);
    raw = static_cast<std::uint16_t>(clamped);
  }
  if (raw == kIscanShortRecordWord) raw = kIscanShortRecordWord + 1;
  return raw;
}

}  // namespace persuade::tracker
