// URIs, the sim: and replay: backends, the TSV recording and fault plans.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "persuade/core/clock.hpp"
#include "persuade/core/error.hpp"
#include "persuade/tracker/emulator.hpp"
#include "persuade/tracker/recording.hpp"
#include "persuade/tracker/sim.hpp"
#include "persuade/tracker/tracker.hpp"
#include "test_support.hpp"

namespace persuade::tracker {
namespace {

std::string error_of(const std::string& uri) {
  try {
    ManualClock clock;
    TrackerOptions o;
    o.clock = &clock;
    open_tracker(uri, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TrackerUri, UnknownSchemeIsNamedWithAHint) {
  EXPECT_EQ(error_of("isacn:/dev/ttyUSB0"),
            "tracker URI 'isacn:/dev/ttyUSB0': unknown scheme 'isacn:' (did you mean iscan:?)");
  EXPECT_EQ(error_of("/dev/ttyUSB0"),
            "tracker URI '/dev/ttyUSB0': expected <scheme>:..., one of iscan:, gazepoint://, "
            "pupil://, sim:, replay:");
}

TEST(TrackerUri, UnknownParameterAndBadValuesAreNamed) {
  EXPECT_EQ(
      error_of("iscan:/dev/ttyUSB0?baud=115200&rtae=60"),
      "tracker URI 'iscan:/dev/ttyUSB0?baud=115200&rtae=60': unknown parameter 'rtae' (did you "
      "mean rate?)");
  EXPECT_EQ(
      error_of("iscan:/dev/ttyUSB0?baud=12345"),
      "tracker URI 'iscan:/dev/ttyUSB0?baud=12345': baud 12345 is not supported (one of 9600, "
      "19200, 38400, 57600, 115200, 230400, 460800, 500000, 921600, 1000000, 2000000)");
  EXPECT_EQ(error_of("iscan:/dev/ttyUSB0?words=x,y,gaze"),
            "tracker URI 'iscan:/dev/ttyUSB0?words=x,y,gaze': words: unknown word meaning 'gaze' "
            "(expected x, y, pupil, seq, confidence or other)");
  EXPECT_EQ(error_of("sim:?noise_px=-1"),
            "tracker URI 'sim:?noise_px=-1': noise_px: must not be negative");
  EXPECT_EQ(
      error_of("iscan:/dev/ttyUSB0?start=0x1ff"),
      "tracker URI 'iscan:/dev/ttyUSB0?start=0x1ff': start: a command byte is 0..255 (0x00..0xff)");
}

TEST(TrackerUri, FormatParsesRolesAndSignedness) {
  const IscanFormat f = parse_iscan_format("x,y,other,seq", "0,1");
  EXPECT_EQ(f.word_count(), 4u);
  EXPECT_EQ(f.word_of(WordRole::sequence), 3);
  EXPECT_TRUE(f.is_signed(0));
  EXPECT_TRUE(f.is_signed(1));
  EXPECT_FALSE(f.is_signed(2));
  EXPECT_EQ(parse_iscan_format("x,y", "all").signed_mask, 0b11);
  EXPECT_EQ(format_words(f), "x,y,other,seq");
}

TEST(SimTracker, EmitsOneSamplePerPeriodOfTheInjectedClock) {
  ManualClock clock(5'000'000);
  TrackerOptions o;
  o.clock = &clock;
  auto sim = open_tracker("sim:?rate=60&words=x,y,pupil,seq", o);
  sim->start();
  std::vector<TrackerSample> buf(1000);
  clock.advance_by(1'000'000);  // one second
  const std::size_t n = sim->pull(buf);
  ASSERT_EQ(n, 61u);  // samples at 0, 1/60, ..., 60/60 s
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(buf[i].gaze.index, static_cast<std::int64_t>(i));
    EXPECT_EQ(buf[i].gaze.device_time_us, std::llround(static_cast<double>(i) * 1e6 / 60));
    EXPECT_EQ(buf[i].gaze.host_time_us, 5'000'000 + buf[i].gaze.device_time_us);
    EXPECT_EQ(buf[i].words[3], i);
  }
  EXPECT_EQ(sim->pull(buf), 0u);
  EXPECT_TRUE(sim->capabilities().accepts_calibration_commands);
}

TEST(SimTracker, TrackLossGivesZeroWordsAndTheFlag) {
  ManualClock clock;
  SimConfig c;
  c.loss_probability = 1.0;
  SimTracker sim(c, clock, nullptr);
  sim.start();
  clock.advance_by(100'000);
  std::vector<TrackerSample> buf(10);
  const std::size_t n = sim.pull(buf);
  ASSERT_GT(n, 0u);
  EXPECT_EQ(buf[0].words[0], 0);
  EXPECT_EQ(buf[0].words[1], 0);
  EXPECT_NE(buf[0].gaze.flags & kSampleTrackLost, 0u);
  EXPECT_EQ(sim.stats().track_lost, static_cast<std::int64_t>(n));
}

TEST(ScriptedGaze, InterpolatesAndReportsBadRows) {
  testing::TempDir dir;
  testing::write_text(dir / "g.tsv", "time_ms\tx_px\ty_px\n0\t100\t200\n1000\t300\t400\n");
  const auto g = ScriptedGaze::load(dir / "g.tsv");
  EXPECT_DOUBLE_EQ(g->gaze_at(500'000).x_px, 200);
  EXPECT_DOUBLE_EQ(g->gaze_at(5'000'000).y_px, 400);
  testing::write_text(dir / "bad.tsv", "time_ms\tx_px\ty_px\n0\t100\t200\n10\tabc\t1\n");
  try {
    ScriptedGaze::load(dir / "bad.tsv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "bad.tsv").string() + ":3:2: x_px: expected a number, got 'abc'");
  }
}

TEST(Recording, RoundTripsAndReplaysAtFullSpeedAndAtPace) {
  ManualClock clock;
  TrackerOptions o;
  o.clock = &clock;
  auto sim = open_tracker("sim:?rate=100&noise_px=3&loss=0.1&seed=3", o);
  sim->start();
  clock.advance_by(2'000'000);
  std::vector<TrackerSample> samples(1000);
  samples.resize(sim->pull(samples));
  ASSERT_EQ(samples.size(), 201u);
  testing::TempDir dir;
  {
    std::ofstream out(dir / "r.tsv");
    TsvRecordingWriter w(out,
                         RecordingHeader{"sim:?rate=100", 100, sim->capabilities().format, ""});
    for (const auto& s : samples) w.write(s);
    w.write(Message{1000, 2000, "stimulus_onset 1"});
  }
  const TsvRecording rec = read_tsv_recording(dir / "r.tsv");
  ASSERT_EQ(rec.samples.size(), samples.size());
  EXPECT_EQ(rec.header.rate_hz, 100);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(rec.samples[i].words, samples[i].words);
    EXPECT_EQ(rec.samples[i].gaze.flags, samples[i].gaze.flags);
    EXPECT_EQ(rec.samples[i].gaze.device_time_us, samples[i].gaze.device_time_us);
    if (std::isfinite(samples[i].gaze.raw_x)) {
      EXPECT_DOUBLE_EQ(rec.samples[i].gaze.raw_x, samples[i].gaze.raw_x);
    }
  }
  ASSERT_EQ(rec.messages.size(), 1u);
  EXPECT_EQ(rec.messages[0].text, "stimulus_onset 1");

  ManualClock replay_clock;
  TrackerOptions ro;
  ro.clock = &replay_clock;
  auto fast = open_tracker("replay:" + (dir / "r.tsv").string() + "?speed=max", ro);
  fast->start();
  std::vector<TrackerSample> buf(1000);
  EXPECT_EQ(fast->pull(buf), samples.size());
  EXPECT_TRUE(fast->finished());

  auto paced = open_tracker("replay:" + (dir / "r.tsv").string(), ro);
  paced->start();
  replay_clock.advance_by(500'000);
  EXPECT_EQ(paced->pull(buf), 51u);  // device times 0..500 ms at 100 Hz
  EXPECT_FALSE(paced->finished());
}

TEST(Recording, MalformedRowsAreReportedWithLineAndColumn) {
  testing::TempDir dir;
  testing::write_text(
      dir / "r.tsv",
      "# words\tx,y\nindex\tdevice_time_us\thost_time_us\tw0\tw1\traw_x\traw_y\tpupil\t"
      "x_px\ty_px\tflags\n0\t0\t0\t1\t2\t0.1\t0.2\tnan\tnan\tnan\t0\n1\t16667\t16667\t1\t99999\t0."
      "1\t0.2\tnan\tnan\tnan\t0\n");
  try {
    read_tsv_recording(dir / "r.tsv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "r.tsv").string() + ":4:5: word: 99999 is outside 0..65535");
  }
}

TEST(FaultPlan, ParsesTheIssuesExample) {
  const FaultPlan p =
      FaultPlan::parse("garbage=0.01,truncate=0.02,stall=200ms@5s,hangup@20s,hangup=2s@30s");
  EXPECT_DOUBLE_EQ(p.garbage_probability, 0.01);
  EXPECT_DOUBLE_EQ(p.truncate_probability, 0.02);
  ASSERT_EQ(p.stalls.size(), 1u);
  EXPECT_EQ(p.stalls[0].at_us, 5'000'000);
  EXPECT_EQ(p.stalls[0].duration_us, 200'000);
  ASSERT_EQ(p.hangups.size(), 2u);
  EXPECT_EQ(p.hangups[0].duration_us, 500'000);
  EXPECT_EQ(p.hangups[1].at_us, 30'000'000);
  EXPECT_EQ(p.hangups[1].duration_us, 2'000'000);
}

TEST(FaultPlan, BadItemsAreNamed) {
  auto message = [](const char* spec) {
    try {
      FaultPlan::parse(spec);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message("garbge=0.1"), "--faults: unknown fault 'garbge' (did you mean garbage?)");
  EXPECT_EQ(message("garbage=2"),
            "--faults: 'garbage=2': expected a probability per record in 0..1, e.g. garbage=0.01");
  EXPECT_EQ(message("stall@5s"),
            "--faults: 'stall@5s': a stall needs a duration, e.g. stall=200ms@5s");
  EXPECT_EQ(message("hangup@soon"),
            "--faults: 'hangup@soon': expected a duration like 200ms or 5s, got 'soon'");
}

}  // namespace
}  // namespace persuade::tracker
