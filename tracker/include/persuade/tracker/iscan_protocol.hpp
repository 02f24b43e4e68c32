#pragma once
// The ISCAN binary serial record format and an incremental parser for it.
//
// No official document is public; five open-source drivers agree on this:
// a record is the header 0x44 0x44 ("DD") followed by N <= 6 little-endian
// 16-bit words, each a selected tracker output x 10 (one decimal). Which word
// means what, and whether words are signed, is configuration. A record whose
// x and y words are both 0 means the track was lost. The host sends single
// command bytes (0x80 start, 0x81 stop on most units; 0x84/0x88 on some).
//
// Thread safety: IscanParser is a plain value; use one per byte stream from
// one thread. It never allocates after construction.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace persuade::tracker {

inline constexpr std::uint8_t kIscanHeaderByte = 0x44;
inline constexpr std::uint16_t kIscanShortRecordWord = 0x4444;
inline constexpr std::size_t kIscanMaxWords = 6;

/// What one output word carries.
enum class WordRole : std::uint8_t {
  x,         ///< horizontal gaze in tracker space (e.g. P-CR H)
  y,         ///< vertical gaze in tracker space (e.g. P-CR V)
  pupil,     ///< pupil size
  sequence,  ///< a record counter (the emulator's --sequence-word; not an ISCAN output)
  other,     ///< recorded raw, otherwise ignored
};

/// "x", "y", "pupil", "seq", "other" (also "-" for other). Throws InputError.
WordRole parse_word_role(std::string_view name);
std::string_view word_role_name(WordRole role);

/// Host command bytes. Defaults follow the common ETL-500 set-up and one
/// public driver's calibration commands.
struct IscanCommands {
  std::uint8_t start = 0x80;
  std::uint8_t stop = 0x81;
  std::uint8_t enter_calibration = 0x93;
  std::uint8_t select_point_base = 0x98;  ///< + point index 0..4
  std::uint8_t accept_point = 0x97;
};

/// Layout of one record stream.
struct IscanFormat {
  std::vector<WordRole> roles{WordRole::x, WordRole::y, WordRole::pupil};  ///< 1..6 words
  std::uint8_t signed_mask = 0;  ///< bit i set: word i is two's-complement int16

  std::size_t word_count() const { return roles.size(); }
  std::size_t record_bytes() const { return 2 + 2 * roles.size(); }
  bool is_signed(std::size_t word) const { return ((signed_mask >> word) & 1u) != 0; }
  /// Index of the first word with `role`, or -1.
  int word_of(WordRole role) const;
  /// Device value of a raw word: (signed or unsigned 16-bit) / 10.
  double value(std::size_t word, std::uint16_t raw) const;
  /// Throws InputError when there are no words or more than six.
  void validate() const;
};

/// One complete record as received.
struct IscanRecord {
  std::array<std::uint16_t, kIscanMaxWords> words{};
  std::uint8_t word_count = 0;
};

/// Byte-stream counters of a parser. A "parse loss" is a short record (the
/// header of the next record arrived before this one was complete) or a run
/// of garbage bytes between records.
struct IscanParserCounters {
  std::int64_t records = 0;        ///< complete records emitted
  std::int64_t garbage_bytes = 0;  ///< bytes skipped while hunting for a header
  std::int64_t garbage_runs = 0;   ///< separate runs of such bytes (resynchronisations)
  std::int64_t short_records = 0;  ///< records cut short by the next header (0x4444 word)
};

/// Incremental ISCAN record parser.
///
/// In sync, it reads fixed-length records, so a 0x44 0x44 pair that is not
/// word-aligned inside a record is data. A word equal to 0x4444 marks a short
/// record: it is taken as the next record's header and the incomplete record
/// is counted in short_records (a full record whose word is genuinely 17476
/// raw units is indistinguishable and is treated the same way, as the public
/// drivers do). Out of sync it skips bytes until 0x44 0x44.
class IscanParser {
 public:
  explicit IscanParser(std::size_t word_count);

  /// Feeds bytes; calls on_record(const IscanRecord&, std::size_t end) for
  /// every record completed, `end` being the offset one past its last byte.
  template <class OnRecord>
  void feed(std::span<const std::uint8_t> bytes, OnRecord&& on_record);

  /// Forgets a partial record (after a reconnect); a partial record in
  /// progress counts as a short record.
  void reset();

  const IscanParserCounters& counters() const { return counters_; }
  std::size_t word_count() const { return word_count_; }

 private:
  enum class State : std::uint8_t { hunting, header_one, body, in_sync };
  void count_garbage(std::int64_t bytes);

  std::size_t word_count_;
  State state_ = State::hunting;
  bool in_garbage_run_ = false;
  std::size_t body_pos_ = 0;
  std::uint8_t low_byte_ = 0;
  IscanRecord record_{};
  IscanParserCounters counters_{};
};

/// Appends one complete record (header + words) to `out`.
void append_iscan_record(std::span<const std::uint16_t> words, std::vector<std::uint8_t>& out);
/// Raw word for a device value (value x 10, rounded; clamped to the 16-bit range
/// of the signedness; 0x4444 is nudged to 0x4445 so it never looks like a header).
std::uint16_t encode_iscan_word(double value, bool is_signed);

// ---- implementation of the hot path (inline for the acquisition thread) ----

inline void IscanParser::count_garbage(std::int64_t bytes) {
  counters_.garbage_bytes += bytes;
  if (!in_garbage_run_) {
    ++counters_.garbage_runs;
    in_garbage_run_ = true;
  }
}

template <class OnRecord>
void IscanParser::feed(std::span<const std::uint8_t> bytes, OnRecord&& on_record) {
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    const std::uint8_t b = bytes[i];
    switch (state_) {
      case State::in_sync:
      case State::hunting:
        if (b == kIscanHeaderByte) {
          state_ = State::header_one;
        } else {
          count_garbage(1);
          state_ = State::hunting;
        }
        break;
      case State::header_one:
        if (b == kIscanHeaderByte) {
          in_garbage_run_ = false;
          state_ = State::body;
          body_pos_ = 0;
        } else {
          count_garbage(2);  // the lone 0x44 and this byte
          state_ = State::hunting;
        }
        break;
      case State::body:
        if ((body_pos_ & 1u) == 0) {
          low_byte_ = b;
          ++body_pos_;
          break;
        }
        {
          const auto word = static_cast<std::uint16_t>(low_byte_ | (b << 8));
          if (word == kIscanShortRecordWord) {
            ++counters_.short_records;
            body_pos_ = 0;  // that word was the next record's header
            break;
          }
          record_.words[body_pos_ / 2] = word;
          ++body_pos_;
          if (body_pos_ == 2 * word_count_) {
            record_.word_count = static_cast<std::uint8_t>(word_count_);
            ++counters_.records;
            state_ = State::in_sync;
            on_record(static_cast<const IscanRecord&>(record_), i + 1);
          }
        }
        break;
    }
  }
}

}  // namespace persuade::tracker
