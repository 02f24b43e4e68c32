// The ISCAN parser on hand-written byte sequences.
#include <gtest/gtest.h>

#include <vector>

#include "persuade/core/error.hpp"
#include "persuade/tracker/iscan_protocol.hpp"

namespace persuade::tracker {
namespace {

using Bytes = std::vector<std::uint8_t>;

struct Parsed {
  std::vector<std::vector<std::uint16_t>> records;
  std::vector<std::size_t> ends;
};

Parsed parse(IscanParser& parser, const Bytes& bytes) {
  Parsed p;
  parser.feed(bytes, [&](const IscanRecord& r, std::size_t end) {
    p.records.emplace_back(r.words.begin(), r.words.begin() + r.word_count);
    p.ends.push_back(end);
  });
  return p;
}

TEST(IscanParser, ReadsConsecutiveRecordsLittleEndian) {
  IscanParser parser(3);
  const Bytes bytes{0x44, 0x44, 0x34, 0x12, 0x02, 0x00, 0xff, 0xff,
                    0x44, 0x44, 0x01, 0x00, 0x00, 0x01, 0x10, 0x27};
  const Parsed p = parse(parser, bytes);
  ASSERT_EQ(p.records.size(), 2u);
  EXPECT_EQ(p.records[0], (std::vector<std::uint16_t>{0x1234, 0x0002, 0xffff}));
  EXPECT_EQ(p.records[1], (std::vector<std::uint16_t>{0x0001, 0x0100, 10000}));
  EXPECT_EQ(p.ends, (std::vector<std::size_t>{8, 16}));
  EXPECT_EQ(parser.counters().garbage_bytes, 0);
  EXPECT_EQ(parser.counters().short_records, 0);
}

TEST(IscanParser, RecordSplitAtEveryByteGivesTheSameRecord) {
  const Bytes bytes{0x44, 0x44, 0x10, 0x20, 0x30, 0x40, 0x50, 0x60};
  for (std::size_t split = 0; split <= bytes.size(); ++split) {
    IscanParser parser(3);
    const Parsed a =
        parse(parser, Bytes(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(split)));
    const Parsed b =
        parse(parser, Bytes(bytes.begin() + static_cast<std::ptrdiff_t>(split), bytes.end()));
    ASSERT_EQ(a.records.size() + b.records.size(), 1u) << "split at " << split;
    const auto& r = a.records.empty() ? b.records[0] : a.records[0];
    EXPECT_EQ(r, (std::vector<std::uint16_t>{0x2010, 0x4030, 0x6050})) << "split at " << split;
  }
}

TEST(IscanParser, HeaderPairAcrossWordsInsideARecordIsData) {
  // w0 = 0x4400 (bytes 00 44) and w1 = 0x0044 (bytes 44 00): "44 44" sits
  // across the word boundary and must not resynchronise the parser.
  IscanParser parser(3);
  const Bytes bytes{0x44, 0x44, 0x00, 0x44, 0x44, 0x00, 0x07, 0x00,
                    0x44, 0x44, 0x01, 0x00, 0x02, 0x00, 0x03, 0x00};
  const Parsed p = parse(parser, bytes);
  ASSERT_EQ(p.records.size(), 2u);
  EXPECT_EQ(p.records[0], (std::vector<std::uint16_t>{0x4400, 0x0044, 7}));
  EXPECT_EQ(p.records[1], (std::vector<std::uint16_t>{1, 2, 3}));
  EXPECT_EQ(parser.counters().garbage_bytes, 0);
}

TEST(IscanParser, GarbageRunsAreSkippedAndCounted) {
  IscanParser parser(2);
  const Bytes bytes{0x01, 0x02, 0x44, 0x03,               // garbage, incl. a lone 0x44
                    0x44, 0x44, 0x0a, 0x00, 0x14, 0x00,   // record
                    0xaa, 0xbb, 0xcc,                     // garbage between records
                    0x44, 0x44, 0x1e, 0x00, 0x28, 0x00};  // record
  const Parsed p = parse(parser, bytes);
  ASSERT_EQ(p.records.size(), 2u);
  EXPECT_EQ(p.records[0], (std::vector<std::uint16_t>{10, 20}));
  EXPECT_EQ(p.records[1], (std::vector<std::uint16_t>{30, 40}));
  EXPECT_EQ(parser.counters().garbage_bytes, 7);
  EXPECT_EQ(parser.counters().garbage_runs, 2);
}

TEST(IscanParser, Word4444MarksAShortRecordAndStartsTheNext) {
  IscanParser parser(3);
  const Bytes bytes{0x44, 0x44, 0x05, 0x00,  // header + one word, cut short
                    0x44, 0x44, 0x01, 0x00, 0x02, 0x00, 0x03, 0x00};  // complete record
  const Parsed p = parse(parser, bytes);
  ASSERT_EQ(p.records.size(), 1u);
  EXPECT_EQ(p.records[0], (std::vector<std::uint16_t>{1, 2, 3}));
  EXPECT_EQ(parser.counters().short_records, 1);
  EXPECT_EQ(parser.counters().garbage_bytes, 0);
}

TEST(IscanParser, HeaderOnlyRecordsAreShortRecords) {
  IscanParser parser(2);
  const Bytes bytes{0x44, 0x44, 0x44, 0x44, 0x44, 0x44, 0x09, 0x00, 0x08, 0x00};
  const Parsed p = parse(parser, bytes);
  ASSERT_EQ(p.records.size(), 1u);
  EXPECT_EQ(p.records[0], (std::vector<std::uint16_t>{9, 8}));
  EXPECT_EQ(parser.counters().short_records, 2);
}

TEST(IscanParser, ResetCountsAPartialRecordAsShort) {
  IscanParser parser(3);
  parse(parser, Bytes{0x44, 0x44, 0x01});
  parser.reset();
  EXPECT_EQ(parser.counters().short_records, 1);
  const Parsed p = parse(parser, Bytes{0x44, 0x44, 1, 0, 2, 0, 3, 0});
  EXPECT_EQ(p.records.size(), 1u);
}

TEST(IscanFormat, SignedAndUnsignedWordsDecodeByConfiguration) {
  IscanFormat f;
  f.roles = {WordRole::x, WordRole::y};
  f.signed_mask = 0b01;  // word 0 signed, word 1 unsigned
  EXPECT_DOUBLE_EQ(f.value(0, 0xfff6), -1.0);
  EXPECT_DOUBLE_EQ(f.value(1, 0xfff6), 6552.6);
  EXPECT_DOUBLE_EQ(f.value(0, 12345), 1234.5);
  EXPECT_DOUBLE_EQ(f.value(1, 0), 0.0);
}

TEST(IscanFormat, EncodingRoundTripsAndAvoidsTheHeaderWord) {
  EXPECT_EQ(encode_iscan_word(123.4, false), 1234);
  EXPECT_EQ(encode_iscan_word(-1.0, true), 0xfff6);
  EXPECT_EQ(encode_iscan_word(-5.0, false), 0);         // clamped to unsigned range
  EXPECT_EQ(encode_iscan_word(1747.6, false), 0x4445);  // 0x4444 would read as a header
}

TEST(IscanParser, RejectsImpossibleWordCounts) {
  EXPECT_THROW(IscanParser(0), InputError);
  try {
    IscanParser parser(7);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "words: an ISCAN record has 1 to 6 words, got 7");
  }
}

}  // namespace
}  // namespace persuade::tracker
