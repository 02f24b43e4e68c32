// Gaze readers: project TSV, mapped CSV/TSV, EyeLink ASC, and their errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "persuade/analysis/gaze_io.hpp"
#include "persuade/core/error.hpp"
#include "test_support.hpp"

namespace pa = persuade::analysis;
using persuade::InputError;

namespace {

pa::GazeRecording parse(std::string_view text, pa::GazeReadOptions options = {}) {
  if (options.format == pa::GazeFormat::automatic) options.format = pa::GazeFormat::tsv;
  return pa::parse_gaze_text(text, "g.tsv", options);
}

std::string error_of(std::string_view text, pa::GazeReadOptions options = {}) {
  try {
    parse(text, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(GazeTsv, ReadsProjectColumnsInMilliseconds) {
  const auto r = parse(
      "time_ms\tx_px\ty_px\tpupil\tvalid\n"
      "0\t100.5\t200\t3.5\t1\n"
      "16.667\t101\t201\t3.6\t1\n");
  ASSERT_EQ(r.trace.size(), 2u);
  EXPECT_EQ(r.trace.time_us[0], 0);
  EXPECT_EQ(r.trace.time_us[1], 16667);
  EXPECT_DOUBLE_EQ(r.trace.x_px[0], 100.5);
  EXPECT_DOUBLE_EQ(r.trace.y_px[1], 201);
  EXPECT_DOUBLE_EQ(r.trace.pupil[1], 3.6);
  EXPECT_EQ(r.trace.valid[0], 1);
  EXPECT_EQ(r.format, pa::GazeFormat::tsv);
}

TEST(GazeTsv, ReadsMicrosecondsAndExtraColumnsInAnyOrder) {
  const auto r = parse("y_px\tnote\ttime_us\tx_px\n200\tA\t1000\t100\n201\tB\t2000\t101\n");
  ASSERT_EQ(r.trace.size(), 2u);
  EXPECT_EQ(r.trace.time_us[1], 2000);
  EXPECT_DOUBLE_EQ(r.trace.x_px[1], 101);
  EXPECT_TRUE(std::isnan(r.trace.pupil[0]));
}

TEST(GazeTsv, NanEmptyZeroZeroAndValidZeroAreInvalidSamples) {
  const auto r = parse(
      "time_ms\tx_px\ty_px\tvalid\n"
      "0\t10\t10\t1\n"
      "1\tnan\t10\t1\n"
      "2\t\t10\t1\n"
      "3\t0\t0\t1\n"
      "4\t10\t10\t0\n"
      "5\t0\t10\t\n");
  ASSERT_EQ(r.trace.size(), 6u);
  const std::vector<std::uint8_t> expected{1, 0, 0, 0, 0, 1};
  EXPECT_EQ(r.trace.valid, expected);
  EXPECT_TRUE(std::isnan(r.trace.x_px[3]));
  EXPECT_DOUBLE_EQ(r.trace.x_px[5], 0.0);  // x = 0 alone is a real screen edge
}

TEST(GazeTsv, SkipsCommentsBlankLinesAndCrlf) {
  const auto r =
      parse("# recorded by persuade\r\ntime_ms\tx_px\ty_px\r\n\r\n0\t1\t2\r\n# note\n5\t3\t4\r\n");
  ASSERT_EQ(r.trace.size(), 2u);
  EXPECT_DOUBLE_EQ(r.trace.y_px[1], 4);
}

TEST(GazeTsv, OutOfOrderTimestampNamesFileLineAndBothTimes) {
  EXPECT_EQ(error_of("time_ms\tx_px\ty_px\n0\t1\t1\n33.3\t1\t1\n16.0\t1\t1\n"),
            "g.tsv:4:1: timestamp out of order: time_ms 16.0 is not after the previous "
            "sample's 33.3 (line 3)");
}

TEST(GazeTsv, DuplicateTimestampIsAnError) {
  EXPECT_EQ(error_of("time_ms\tx_px\ty_px\n0\t1\t1\n0\t2\t2\n"),
            "g.tsv:3:1: duplicate timestamp: time_ms 0 is not after the previous sample's 0 "
            "(line 2)");
}

TEST(GazeTsv, NonNumericCellNamesLineColumnAndValue) {
  EXPECT_EQ(error_of("time_ms\tx_px\ty_px\n0\t1\t1\n10\tabc\t1\n"),
            "g.tsv:3:2: column 'x_px': expected a number, got 'abc'");
}

TEST(GazeTsv, MissingColumnListsHeaderAndSuggests) {
  EXPECT_EQ(error_of("time_ms\tx_px\ty_pix\n0\t1\t1\n"),
            "g.tsv:1: missing column 'y_px' (header has: time_ms, x_px, y_pix); did you mean "
            "'y_pix'?");
  EXPECT_EQ(error_of("t\tx_px\ty_px\n0\t1\t1\n"),
            "g.tsv:1: missing column 'time_ms' or 'time_us' (header has: t, x_px, y_px)");
}

TEST(GazeTsv, ShortLineNamesTheMissingColumn) {
  EXPECT_EQ(error_of("time_ms\tx_px\ty_px\n0\t1\t1\n10\t1\n"),
            "g.tsv:3:3: line has 2 cells, column 'y_px' is missing");
}

TEST(GazeTsv, EmptyTimeIsAnError) {
  EXPECT_EQ(error_of("time_ms\tx_px\ty_px\n\t1\t1\n"), "g.tsv:2:1: column 'time_ms': empty time");
}

TEST(GazeTsv, EmptyFileAndHeaderOnlyAreErrors) {
  EXPECT_EQ(error_of(""), "g.tsv: empty file (no header line)");
  EXPECT_EQ(error_of("time_ms\tx_px\ty_px\n"), "g.tsv:1: no samples after the header");
}

TEST(GazeCsv, ColumnMappingWithSecondsAndValidity) {
  pa::GazeReadOptions o;
  o.format = pa::GazeFormat::csv;
  o.columns = pa::ColumnMapping::parse("time=timestamp:s,x=gaze x,y=gaze y,valid=ok,pupil=pd");
  const auto r = pa::parse_gaze_text(
      "\"timestamp\",\"gaze x\",\"gaze y\",\"pd\",\"ok\"\n1.5,10,20,3.0,1\n1.5166,11,21,3.1,0\n",
      "other.csv", o);
  ASSERT_EQ(r.trace.size(), 2u);
  EXPECT_EQ(r.trace.time_us[0], 1500000);
  EXPECT_EQ(r.trace.time_us[1], 1516600);
  EXPECT_DOUBLE_EQ(r.trace.x_px[0], 10);
  EXPECT_DOUBLE_EQ(r.trace.pupil[0], 3.0);
  EXPECT_EQ(r.trace.valid[1], 0);
  EXPECT_EQ(r.format, pa::GazeFormat::csv);
}

TEST(GazeCsv, SemicolonSeparatedIsSniffedFromTheHeader) {
  pa::GazeReadOptions o;
  o.columns = pa::ColumnMapping::parse("time=t:us,x=gx,y=gy");
  const auto r = pa::parse_gaze_text("t;gx;gy\n100;1;2\n200;3;4\n", "s.csv", o);
  ASSERT_EQ(r.trace.size(), 2u);
  EXPECT_EQ(r.trace.time_us[1], 200);
}

TEST(GazeCsv, MappedColumnMissingNamesTheRole) {
  pa::GazeReadOptions o;
  o.columns = pa::ColumnMapping::parse("time=t,x=gx,y=gy");
  EXPECT_EQ(error_of("t,gx,gz\n0,1,2\n", o),
            "g.tsv:1: missing column 'gy' (mapped to y) (header has: t, gx, gz); did you mean "
            "'gz'?");
}

TEST(ColumnMapping, RejectsUnknownKeysUnitsAndMissingRoles) {
  const auto message = [](std::string_view spec) {
    try {
      pa::ColumnMapping::parse(spec);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message("time=t:min,x=a,y=b"),
            "column mapping 'time=t:min,x=a,y=b': unknown time unit 'min' (choose s, ms or us)");
  EXPECT_EQ(message("time=t,x=a,z=b"),
            "column mapping 'time=t,x=a,z=b': unknown key 'z' (keys: time, x, y, pupil, valid)");
  EXPECT_EQ(message("time=t,x=a"), "column mapping 'time=t,x=a': 'y=COLUMN' is required");
  EXPECT_EQ(pa::ColumnMapping::parse("time=t:us,x=a,y=b,valid=v").to_string(),
            "time=t:us,x=a,y=b,valid=v");
}

namespace {
constexpr const char* kBinocularAsc =
    "** CONVERTED FROM test.edf\n"
    "** DATE: Mon Jan  1 00:00:00 2024\n"
    "MSG\t1000 !MODE RECORD CD 500 1 1 LR\n"
    "START\t1000 \tLEFT\tRIGHT\tSAMPLES\tEVENTS\n"
    "PRESCALER\t1\n"
    "SAMPLES\tGAZE\tLEFT\tRIGHT\tRATE\t 500.00\tTRACKING\tCR\tFILTER\t2\n"
    "1000\t  640.0\t  512.0\t 1000.0\t  650.0\t  520.0\t 1010.0\t.....\n"
    "1002\t  641.0\t  513.0\t 1001.0\t    .\t    .\t    0.0\t.....\n"
    "MSG\t1003 12 stimulus_onset image=golf.png\n"
    "SFIX L   1002\n"
    "1004\t    .\t    .\t    0.0\t  652.0\t  522.0\t 1012.0\t.....\n"
    "EBLINK R 1002\t1004\t2\n"
    "MSG\t1005 trial end\n"
    "END\t1006 \tSAMPLES\tEVENTS\tRES\t  38.00\t  33.00\n";
}  // namespace

TEST(GazeAsc, BinocularLeftEyeByDefaultWithMissingValues) {
  pa::GazeReadOptions o;
  o.format = pa::GazeFormat::asc;
  const auto r = pa::parse_gaze_text(kBinocularAsc, "rec.asc", o);
  ASSERT_EQ(r.trace.size(), 3u);
  EXPECT_EQ(r.eye, "left");
  EXPECT_EQ(r.trace.time_us[1], 1002000);
  EXPECT_DOUBLE_EQ(r.trace.x_px[1], 641.0);
  EXPECT_DOUBLE_EQ(r.trace.pupil[1], 1001.0);
  EXPECT_EQ(r.trace.valid[2], 0);  // '.' on the left eye
}

TEST(GazeAsc, RightAndAverageEye) {
  pa::GazeReadOptions o;
  o.format = pa::GazeFormat::asc;
  o.eye = pa::AscEye::right;
  const auto right = pa::parse_gaze_text(kBinocularAsc, "rec.asc", o);
  EXPECT_EQ(right.trace.valid[1], 0);
  EXPECT_DOUBLE_EQ(right.trace.x_px[2], 652.0);
  o.eye = pa::AscEye::average;
  const auto avg = pa::parse_gaze_text(kBinocularAsc, "rec.asc", o);
  EXPECT_DOUBLE_EQ(avg.trace.x_px[0], 645.0);  // both eyes valid: mean
  EXPECT_DOUBLE_EQ(avg.trace.x_px[1], 641.0);  // only left valid
  EXPECT_DOUBLE_EQ(avg.trace.x_px[2], 652.0);  // only right valid
}

TEST(GazeAsc, MessagesWithDataViewerOffsets) {
  pa::GazeReadOptions o;
  o.format = pa::GazeFormat::asc;
  const auto r = pa::parse_gaze_text(kBinocularAsc, "rec.asc", o);
  ASSERT_EQ(r.messages.size(), 3u);
  EXPECT_EQ(r.messages[0].text, "!MODE RECORD CD 500 1 1 LR");
  EXPECT_EQ(r.messages[1].device_time_us, 991000);  // 1003 - offset 12
  EXPECT_EQ(r.messages[1].text, "stimulus_onset image=golf.png");
  EXPECT_EQ(r.messages[2].device_time_us, 1005000);
  EXPECT_EQ(r.messages[2].text, "trial end");
}

TEST(GazeAsc, MonocularRightRecording) {
  pa::GazeReadOptions o;
  o.format = pa::GazeFormat::asc;
  const auto r = pa::parse_gaze_text(
      "START\t10\tRIGHT\tSAMPLES\tEVENTS\n10\t 100.0\t 200.0\t 900.0\t...\n12\t 101.5\t 201.0\t "
      "901.0\t...\n",
      "m.asc", o);
  ASSERT_EQ(r.trace.size(), 2u);
  EXPECT_EQ(r.eye, "right");
  EXPECT_DOUBLE_EQ(r.trace.x_px[1], 101.5);
  o.eye = pa::AscEye::left;
  try {
    pa::parse_gaze_text("START\t10\tRIGHT\tSAMPLES\n10\t1\t2\t3\n", "m.asc", o);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "m.asc:2: the recording has only the right eye here, but the left eye was "
                 "requested");
  }
}

TEST(GazeAsc, BadValueAndOutOfOrderAreErrors) {
  pa::GazeReadOptions o;
  o.format = pa::GazeFormat::asc;
  try {
    pa::parse_gaze_text("SAMPLES\tGAZE\tLEFT\n10\t1\tx2\t3\n", "b.asc", o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "b.asc:2:3: sample value: expected a number or '.', got 'x2'");
  }
  try {
    pa::parse_gaze_text("SAMPLES\tGAZE\tLEFT\n10\t1\t2\t3\n8\t1\t2\t3\n", "b.asc", o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "b.asc:3:1: timestamp out of order: time 8 is not after the previous sample's "
                 "10 (line 2)");
  }
}

TEST(GazeFile, ReadsByExtensionAndReportsMissingFile) {
  persuade::testing::TempDir dir;
  persuade::testing::write_text(dir / "r.asc", "10\t1\t2\t3\n12\t1\t2\t3\n");
  const auto r = pa::read_gaze_file(dir / "r.asc");
  EXPECT_EQ(r.format, pa::GazeFormat::asc);
  EXPECT_EQ(r.trace.size(), 2u);
  persuade::testing::write_text(dir / "empty.tsv", "");
  try {
    pa::read_gaze_file(dir / "empty.tsv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "empty.tsv").string() + ": empty file");
  }
  EXPECT_THROW(pa::read_gaze_file(dir / "missing.tsv"), InputError);
}

TEST(SampleInterval, MedianBandMeanRecoversJitteredSixtyHertz) {
  persuade::GazeTrace t;
  // Whole-ms timestamps of a 60 Hz tracker (16, 17, 17, ...) plus one pause.
  const std::vector<persuade::TimeUs> times{0,     16000,  33000,  50000,  66000,
                                            83000, 100000, 500000, 516000, 533000};
  for (auto time : times) t.push_back(time, 1, 1, persuade::kNaN, true);
  // Differences: 16,17,17,16,17,17,(400 excluded),16,17 ms -> mean 16.625 ms.
  EXPECT_NEAR(pa::estimate_sample_interval_us(t), 16625.0, 1e-9);
}

TEST(GazeTsv, NumbersParseExactlyAsStrtod) {
  // The reader's plain-decimal fast path must give the correctly rounded
  // double, like strtod, for every form a tracker writes.
  std::mt19937_64 rng(11);
  std::string text = "time_us\tx_px\ty_px\n";
  std::vector<std::string> xs;
  const char* fixed[] = {"0.1",
                         "-0.3",
                         "1279.999999999",
                         "123456789012345",
                         "0.000000000000001",
                         "1e3",
                         "5.",
                         ".5",
                         "+7.25",
                         "1234567890.1234567",
                         "-0"};
  for (std::size_t k = 0; k < 2000; ++k) {
    std::string x;
    if (k < std::size(fixed)) {
      x = fixed[k];
    } else {
      char buf[64];
      const int decimals = static_cast<int>(rng() % 12);
      std::snprintf(buf, sizeof buf, "%.*f", decimals,
                    static_cast<double>(rng() % 20000000) / 7.0 - 1e6);
      x = buf;
    }
    xs.push_back(x);
    text += std::to_string(k) + "\t" + x + "\t1\n";
  }
  const auto r = parse(text);
  ASSERT_EQ(r.trace.size(), xs.size());
  for (std::size_t k = 0; k < xs.size(); ++k) {
    EXPECT_EQ(r.trace.x_px[k], std::strtod(xs[k].c_str(), nullptr)) << xs[k];
  }
}

namespace {

// A project TSV large enough (> 2 x 4 MB) to be parsed in line-aligned
// chunks on several threads when the machine has more than one CPU; sample
// k has time 1000 k us and x = k + 0.25, every 97th sample is track loss,
// and a comment and a blank line sit in the middle.
std::string large_tsv(std::size_t samples) {
  std::string text = "time_us\tx_px\ty_px\tpupil\tvalid\n";
  text.reserve(samples * 40);
  for (std::size_t k = 0; k < samples; ++k) {
    if (k == samples / 2) text += "# comment in the middle\n\n";
    text += std::to_string(1000 * k) + "\t" + std::to_string(k) + ".25\t512.5\t3.5\t" +
            (k % 97 == 0 ? "0" : "1") + "\n";
  }
  return text;
}

constexpr std::size_t kLargeSamples = 300'000;  // about 10 MB

}  // namespace

TEST(GazeTsvLarge, ChunkedParseKeepsEverySampleInOrder) {
  const auto r = parse(large_tsv(kLargeSamples));
  ASSERT_EQ(r.trace.size(), kLargeSamples);
  for (std::size_t k = 0; k < kLargeSamples; ++k) {
    ASSERT_EQ(r.trace.time_us[k], static_cast<persuade::TimeUs>(1000 * k)) << k;
    if (k % 97 == 0) {
      ASSERT_EQ(r.trace.valid[k], 0) << k;
      ASSERT_TRUE(std::isnan(r.trace.x_px[k])) << k;
    } else {
      ASSERT_EQ(r.trace.valid[k], 1) << k;
      ASSERT_EQ(r.trace.x_px[k], static_cast<double>(k) + 0.25) << k;
    }
    ASSERT_EQ(r.trace.pupil[k], 3.5) << k;
  }
}

TEST(GazeTsvLarge, ErrorNearTheEndNamesItsTrueLine) {
  std::string text = large_tsv(kLargeSamples);
  // Line numbers: 1 header, samples from line 2, two extra lines mid-file.
  const std::size_t bad_sample = kLargeSamples - 10;
  const std::string bad_time = std::to_string(1000 * bad_sample);
  const auto at = text.find("\n" + bad_time + "\t");
  ASSERT_NE(at, std::string::npos);
  text.replace(at + 1 + bad_time.size() + 1, 1, "z");  // x cell "z...25"
  const std::string expected_line = std::to_string(bad_sample + 2 + 2);
  EXPECT_EQ(error_of(text).substr(0, 6 + expected_line.size() + 3),
            "g.tsv:" + expected_line + ":2:");
}

TEST(GazeTsvLarge, TimestampGoingBackAcrossTheMiddleIsAnError) {
  // Every sample of the second half is 1 s too early: the first one of it is
  // out of order wherever the chunks are cut.
  std::string text = "time_us\tx_px\ty_px\n";
  const std::size_t n = 400'000;  // about 10 MB
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t t = k < n / 2 ? 1000 * k : 1000 * k - 1'000'000;
    text += std::to_string(t) + "\t100.25\t200.75\n";
  }
  const std::string line = std::to_string(n / 2 + 2);
  EXPECT_EQ(error_of(text), "g.tsv:" + line + ":1: timestamp out of order: time_us " +
                                std::to_string(1000 * (n / 2) - 1'000'000) +
                                " is not after the previous sample's " +
                                std::to_string(1000 * (n / 2 - 1)) + " (line " +
                                std::to_string(n / 2 + 1) + ")");
}
