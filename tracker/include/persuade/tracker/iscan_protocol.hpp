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
  confidence,  ///< the tracker's confidence in percent (Pupil Core's records; not an ISCAN output)
};

/// "x", "y", "pupil", "seq", "confidence", "other" (also "-" for other).
/// Throws InputError.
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
  /// The confidence (0..1) a record's words carry, NaN when no word has
  /// the confidence role.
  double confidence(std::span<const std::uint16_t> words) const;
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

/// Byte-stream counters of a parser. A "parse loss" is a short record (a
/// header whose record was cut by the next header) or a run of garbage bytes
/// between records.
struct IscanParserCounters {
  std::int64_t records = 0;        ///< complete records emitted
  std::int64_t garbage_bytes = 0;  ///< bytes skipped while hunting for a header
  std::int64_t garbage_runs = 0;   ///< separate runs of such bytes (resynchronisations)
  std::int64_t short_records = 0;  ///< records cut short by the next header
};

/// Incremental ISCAN record parser.
///
/// Records have a fixed length (header + 2 x word_count bytes), so a 0x44
/// 0x44 pair inside a record is normally data. Two rules keep garbage from
/// shifting a record:
///  - A word equal to 0x4444 is always the next record's header: the record
///    it interrupts is counted in short_records (a full record whose word is
///    genuinely 17476 raw units is indistinguishable and is treated the same
///    way, as the public drivers do).
///  - A complete record that holds another 0x44 0x44 pair anywhere after its
///    first byte (including the "44 44 44" of a stray 0x44 before a header,
///    and a last byte 0x44 followed by 0x44) could be garbage followed by a
///    real header. It is emitted only when the two bytes after it are a
///    header; when they are not, it is dropped up to that inner pair (a short
///    record, or one garbage byte for a stray 0x44) and parsing resumes
///    there. Such a record waits for the next bytes; flush() decides it when
///    the port has gone quiet (the bytes received then end at a record
///    boundary: see flush()).
/// Every other record is emitted as soon as its last byte arrives. The
/// result depends only on the bytes and on where flush() is called, never on
/// how the bytes are split between feed() calls.
class IscanParser {
 public:
  explicit IscanParser(std::size_t word_count);

  /// Feeds bytes; calls on_record(const IscanRecord&) for every record
  /// decided.
  template <class OnRecord>
  void feed(std::span<const std::uint8_t> bytes, OnRecord&& on_record);

  /// The port is quiet (no byte for a while): a complete record that waits
  /// for the bytes after it is emitted (the bytes received end at a record
  /// boundary, or inside the next header). Partial records stay.
  template <class OnRecord>
  void flush(OnRecord&& on_record);

  /// True while a complete record waits for the bytes after it.
  bool waiting() const;

  /// Forgets a partial record (after a reconnect; call flush() first); a
  /// header in progress counts as a short record.
  void reset();

  const IscanParserCounters& counters() const { return counters_; }
  std::size_t word_count() const { return word_count_; }

 private:
  enum class Verdict : std::uint8_t { need_more, emit, garbage, cut_short, reject };
  struct Decision {
    Verdict verdict = Verdict::need_more;
    std::size_t drop = 0;  ///< bytes to drop for garbage, cut_short and reject
  };
  /// What the bytes at the front of the window allow. `quiet`: no more bytes
  /// are coming for now (flush).
  Decision judge(bool quiet) const;
  /// Applies decisions until the window needs more bytes.
  template <class OnRecord>
  void settle(OnRecord& on_record, bool quiet);
  /// Emits the record at the front of the window and drops its bytes.
  template <class OnRecord>
  void emit_front(OnRecord& on_record);
  /// With exactly one record's bytes in the window, every earlier word
  /// already judged: true when judge() would emit it (no header in its last
  /// word or at an odd offset, last byte not 0x44), decided without it.
  bool plain_record_complete() const;
  void drop_front(std::size_t n);
  void count_garbage(std::int64_t bytes);
  bool is_header_at(std::size_t i) const {
    return window_[i] == kIscanHeaderByte && window_[i + 1] == kIscanHeaderByte;
  }

  std::size_t word_count_;
  std::size_t record_bytes_;
  // The bytes not yet decided: a candidate record starting with its header,
  // plus at most the two bytes after it.
  std::array<std::uint8_t, 2 + 2 * kIscanMaxWords + 2> window_{};
  std::size_t size_ = 0;
  bool in_garbage_run_ = false;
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

inline void IscanParser::drop_front(std::size_t n) {
  for (std::size_t i = n; i < size_; ++i) window_[i - n] = window_[i];
  size_ -= n;
}

inline IscanParser::Decision IscanParser::judge(bool quiet) const {
  const std::size_t n = size_, length = record_bytes_;
  if (n == 0) return {};
  if (window_[0] != kIscanHeaderByte) return {Verdict::garbage, 1};
  if (n < 2) return {};
  if (window_[1] != kIscanHeaderByte) return {Verdict::garbage, 1};
  for (std::size_t at = 2; at + 1 < n && at + 1 < length; at += 2) {
    if (is_header_at(at)) return {Verdict::cut_short, at};
  }
  if (n < length) return {};
  // The first inner 0x44 0x44 pair, if any, where a real header may start:
  // at an odd offset (the loop above found none at an even one).
  std::size_t inner = 0;
  for (std::size_t i = 1; i + 1 < length && inner == 0; i += 2) {
    if (is_header_at(i)) inner = i;
  }
  if (inner == 0) {
    if (window_[length - 1] != kIscanHeaderByte) return {Verdict::emit, 0};
    if (n == length) return {quiet ? Verdict::emit : Verdict::need_more, 0};
    if (window_[length] != kIscanHeaderByte) return {Verdict::emit, 0};
    inner = length - 1;
  }
  // A suspect record: confirmed only by a header right after it.
  if (n > length && window_[length] != kIscanHeaderByte) return {Verdict::reject, inner};
  if (n > length + 1) {
    return window_[length + 1] == kIscanHeaderByte ? Decision{Verdict::emit, 0}
                                                   : Decision{Verdict::reject, inner};
  }
  // Quiet with the record complete (and at most the first byte of the next
  // header after it): the record stands. Reading it as garbage would shift
  // the next record by a byte whenever a writer pauses inside a header.
  return quiet ? Decision{Verdict::emit, 0} : Decision{};
}

template <class OnRecord>
void IscanParser::settle(OnRecord& on_record, bool quiet) {
  for (;;) {
    const Decision d = judge(quiet);
    switch (d.verdict) {
      case Verdict::need_more:
        return;
      case Verdict::garbage:
        count_garbage(static_cast<std::int64_t>(d.drop));
        drop_front(d.drop);
        break;
      case Verdict::cut_short:
      case Verdict::reject:
        if (d.drop >= 2) {
          ++counters_.short_records;
          in_garbage_run_ = false;
        } else {
          count_garbage(1);  // a stray 0x44 before a header
        }
        drop_front(d.drop);
        break;
      case Verdict::emit:
        emit_front(on_record);
        break;
    }
  }
}

template <class OnRecord>
void IscanParser::emit_front(OnRecord& on_record) {
  IscanRecord record;
  record.word_count = static_cast<std::uint8_t>(word_count_);
  for (std::size_t w = 0; w < word_count_; ++w) {
    record.words[w] = static_cast<std::uint16_t>(window_[2 + 2 * w] | (window_[3 + 2 * w] << 8));
  }
  ++counters_.records;
  in_garbage_run_ = false;
  drop_front(record_bytes_);
  on_record(static_cast<const IscanRecord&>(record));
}

inline bool IscanParser::plain_record_complete() const {
  const std::size_t length = record_bytes_;
  if (window_[length - 1] == kIscanHeaderByte || is_header_at(length - 2)) return false;
  for (std::size_t i = 1; i + 1 < length; i += 2) {
    if (is_header_at(i)) return false;
  }
  return true;
}

template <class OnRecord>
void IscanParser::feed(std::span<const std::uint8_t> bytes, OnRecord&& on_record) {
  for (const std::uint8_t b : bytes) {
    if (size_ == 0 && b != kIscanHeaderByte) {
      count_garbage(1);  // hunting: the common garbage path
      continue;
    }
    window_[size_++] = b;
    // Decisions are possible once a header, a word or the record is complete.
    // Below the record's length only the word just completed can change the
    // verdict (settle has looked at every earlier one): a header there cuts
    // the record short. Judging the whole window at every word made the
    // parser 4-5x slower.
    // A record complete at the window's end with nothing suspect in it (the
    // common case) is emitted without judging the window again.
    if (size_ == record_bytes_ && plain_record_complete()) {
      emit_front(on_record);
    } else if (size_ >= record_bytes_ || size_ == 2 ||
               ((size_ & 1u) == 0 && is_header_at(size_ - 2))) {
      settle(on_record, false);
    }
  }
}

template <class OnRecord>
void IscanParser::flush(OnRecord&& on_record) {
  settle(on_record, true);
}

inline bool IscanParser::waiting() const {
  return size_ >= record_bytes_;
}

}  // namespace persuade::tracker
