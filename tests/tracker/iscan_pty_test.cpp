// The iscan: driver through real pseudo-terminals, against the emulator and
// against bytes written by hand.
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "persuade/core/clock.hpp"
#include "persuade/core/error.hpp"
#include "persuade/tracker/emulator.hpp"
#include "persuade/tracker/iscan_tracker.hpp"
#include "test_support.hpp"

namespace persuade::tracker {
namespace {

using namespace std::chrono_literals;

struct Capture {
  std::vector<TrackerSample> samples;
  std::vector<Message> messages;
  TrackerStats stats;
  EmulatorSummary emulated;
};

IscanConfig driver_config(const std::string& link, double rate, int baud) {
  IscanConfig c;
  c.path = link;
  c.rate_hz = rate;
  c.port.baud = baud;
  c.format.roles = {WordRole::x, WordRole::y, WordRole::pupil, WordRole::sequence};
  return c;
}

/// Runs the emulator on a thread and the driver until the emulator is done.
Capture run_through_pty(EmulatorConfig ec, double rate, int baud) {
  testing::TempDir dir;
  ec.link = dir / "iscan";
  ec.rate_hz = rate;
  ec.baud = baud;
  ec.sequence_word = 3;
  SteadyClock clock;
  Emulator emulator(ec, clock);
  std::thread emulation([&] { emulator.run(); });
  IscanTracker tracker(driver_config(ec.link.string(), rate, baud), clock);
  tracker.start();
  Capture cap;
  cap.samples.reserve(static_cast<std::size_t>(ec.seconds * rate) + 100);
  std::vector<TrackerSample> buf(4096);
  auto drain = [&] {
    const std::size_t n = tracker.pull(buf);
    cap.samples.insert(cap.samples.end(), buf.begin(),
                       buf.begin() + static_cast<std::ptrdiff_t>(n));
    for (auto& m : tracker.pull_messages()) cap.messages.push_back(m);
    return n;
  };
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(ec.seconds + 5);
  while (emulator.summary().records_generated < static_cast<std::int64_t>(ec.seconds * rate) &&
         std::chrono::steady_clock::now() < deadline) {
    drain();
    std::this_thread::sleep_for(1ms);
  }
  emulation.join();
  // Let the last bytes arrive, then stop before the pty disappears.
  for (int i = 0; i < 20; ++i) {
    drain();
    std::this_thread::sleep_for(5ms);
  }
  cap.stats = tracker.stats();
  tracker.stop();
  drain();
  cap.emulated = emulator.summary();
  return cap;
}

void expect_consecutive(const Capture& cap, double rate) {
  for (std::size_t i = 0; i < cap.samples.size(); ++i) {
    const auto& s = cap.samples[i];
    ASSERT_EQ(s.gaze.index, static_cast<std::int64_t>(i));
    ASSERT_EQ(s.words[3], i % 16384) << "record " << i;
    ASSERT_EQ(s.gaze.device_time_us, std::llround(static_cast<double>(i) * 1e6 / rate));
    if (i > 0) {
      ASSERT_GE(s.gaze.host_time_us, cap.samples[i - 1].gaze.host_time_us);
    }
  }
}

TEST(IscanPty, SixtyHertzForTenSecondsDeliversSixHundredSamples) {
  EmulatorConfig ec;
  ec.seconds = 10;
  const Capture cap = run_through_pty(ec, 60, 115200);
  EXPECT_EQ(cap.emulated.records_sent, 600);
  ASSERT_EQ(cap.samples.size(), 600u);
  expect_consecutive(cap, 60);
  EXPECT_EQ(cap.stats.sequence_missing, 0);
  EXPECT_EQ(cap.stats.parse_losses(), 0);
  EXPECT_EQ(cap.stats.queue_overflows, 0);
}

TEST(IscanPty, TwoKilohertzAt921600BaudForTenSecondsLosesNothing) {
  EmulatorConfig ec;
  ec.seconds = 10;
  const Capture cap = run_through_pty(ec, 2000, 921600);
  EXPECT_EQ(cap.emulated.records_sent, 20000);
  EXPECT_EQ(cap.emulated.bytes_dropped, 0);
  ASSERT_EQ(cap.samples.size(), 20000u);
  expect_consecutive(cap, 2000);
  EXPECT_EQ(cap.stats.sequence_missing, 0);
  EXPECT_EQ(cap.stats.parse_losses(), 0);
}

TEST(IscanPty, GarbageAndTruncationRecoverEveryValidRecordAndCountEveryBadOne) {
  EmulatorConfig ec;
  ec.seconds = 3;
  ec.seed = 11;
  ec.faults.garbage_probability = 0.03;
  ec.faults.truncate_probability = 0.03;
  const Capture cap = run_through_pty(ec, 1000, 921600);
  const EmulatorSummary& e = cap.emulated;
  ASSERT_GT(e.records_truncated, 20);
  ASSERT_GT(e.garbage_runs, 20);
  EXPECT_EQ(static_cast<std::int64_t>(cap.samples.size()), e.records_sent);
  EXPECT_EQ(cap.stats.records, e.records_sent);
  EXPECT_EQ(cap.stats.short_records, e.records_truncated);
  EXPECT_EQ(cap.stats.garbage_bytes, e.garbage_bytes);
  EXPECT_EQ(cap.stats.garbage_runs, e.garbage_runs);
  EXPECT_EQ(cap.stats.sequence_missing, e.records_truncated);
  // Every sample is a complete record: its index equals its sequence word.
  for (const auto& s : cap.samples) ASSERT_EQ(s.words[3], s.gaze.index % 16384);
}

TEST(IscanPty, HangupIsDetectedReconnectionResumesAndTheGapIsRecorded) {
  EmulatorConfig ec;
  ec.seconds = 2.5;
  ec.faults.hangups.push_back({1'000'000, 300'000});
  const Capture cap = run_through_pty(ec, 200, 115200);
  EXPECT_EQ(cap.emulated.hangups, 1);
  EXPECT_EQ(cap.stats.reconnects, 1);
  EXPECT_GT(cap.stats.disconnected_us, 250'000);
  ASSERT_FALSE(cap.samples.empty());
  // The first sample after the reconnect carries the flag, and device time
  // jumps over the gap (exactly, thanks to the sequence word).
  std::size_t after = 0;
  for (std::size_t i = 0; i < cap.samples.size(); ++i) {
    if ((cap.samples[i].gaze.flags & kSampleAfterReconnect) != 0) after = i;
  }
  ASSERT_GT(after, 0u);
  const auto& s = cap.samples[after];
  EXPECT_EQ(s.words[3], s.gaze.index % 16384);
  EXPECT_GT(s.gaze.device_time_us - cap.samples[after - 1].gaze.device_time_us, 250'000);
  EXPECT_GT(cap.samples.size(), after + 100);  // streaming resumed
  bool hangup = false, reconnected = false;
  for (const auto& m : cap.messages) {
    if (m.text.rfind("tracker_hangup", 0) == 0) {
      hangup = true;
      // Stamped with the newest record before the hang-up (~1 s of device time).
      EXPECT_NEAR(static_cast<double>(m.device_time_us), 1e6, 50'000);
    }
    reconnected = reconnected || m.text.rfind("tracker_reconnected", 0) == 0;
  }
  EXPECT_TRUE(hangup);
  EXPECT_TRUE(reconnected);
  EXPECT_EQ(static_cast<std::int64_t>(cap.samples.size()), cap.emulated.records_sent);
}

TEST(IscanPty, AStallIsASuspectedDropAndTheSequenceWordCountsIt) {
  EmulatorConfig ec;
  ec.seconds = 2;
  ec.faults.stalls.push_back({1'000'000, 200'000});
  const Capture cap = run_through_pty(ec, 60, 115200);
  EXPECT_EQ(cap.emulated.records_stalled, 12);
  EXPECT_EQ(cap.stats.sequence_missing, 12);
  EXPECT_GE(cap.stats.suspected_drops, 1);
  bool flagged = false;
  for (const auto& s : cap.samples) {
    if ((s.gaze.flags & kSampleSuspectedDrop) != 0 && (s.gaze.flags & kSampleSequenceGap) != 0)
      flagged = true;
  }
  EXPECT_TRUE(flagged);
}

/// A pty whose master the test writes by hand.
struct HandPty {
  int master = -1;
  std::string slave;
  HandPty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    grantpt(master);
    unlockpt(master);
    slave = ptsname(master);
  }
  ~HandPty() { ::close(master); }
  void write(const std::vector<std::uint8_t>& bytes) const {
    EXPECT_EQ(::write(master, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
};

TEST(IscanPty, HandWrittenRecordsDecodeWithTrackLossAndSignedWords) {
  HandPty pty;
  SteadyClock clock;
  IscanConfig c;
  c.path = pty.slave;
  c.format.roles = {WordRole::x, WordRole::y};
  c.format.signed_mask = 0b11;
  IscanTracker tracker(c, clock);
  tracker.start();
  pty.write({0x44, 0x44, 0xf6, 0xff, 0x10, 0x27,    // (-1.0, 1000.0)
             0x44, 0x44, 0x00, 0x00, 0x00, 0x00});  // track lost
  std::vector<TrackerSample> buf(8);
  std::size_t n = 0;
  for (int i = 0; i < 200 && n < 2; ++i) {
    n += tracker.pull(std::span(buf).subspan(n));
    std::this_thread::sleep_for(2ms);
  }
  ASSERT_EQ(n, 2u);
  EXPECT_DOUBLE_EQ(buf[0].gaze.raw_x, -1.0);
  EXPECT_DOUBLE_EQ(buf[0].gaze.raw_y, 1000.0);
  EXPECT_EQ(buf[0].gaze.flags & kSampleTrackLost, 0u);
  EXPECT_NE(buf[1].gaze.flags & kSampleTrackLost, 0u);
  EXPECT_EQ(tracker.stats().track_lost, 1);
  tracker.stop();
}

TEST(IscanPty, ATrackerSendingNothingFailsWithOneLine) {
  HandPty pty;
  SteadyClock clock;
  IscanConfig c;
  c.path = pty.slave;
  c.no_data_timeout_ms = 300;
  IscanTracker tracker(c, clock);
  tracker.start();
  std::vector<TrackerSample> buf(8);
  std::string error;
  for (int i = 0; i < 100 && error.empty(); ++i) {
    try {
      tracker.pull(buf);
    } catch (const RunError& e) {
      error = e.what();
    }
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(
      error,
      pty.slave +
          ": no data from the tracker for 300 ms (is it switched on and in binary output mode?)");
  tracker.stop();
}

TEST(IscanPty, BytesWithoutRecordsSuggestTheBaudRate) {
  HandPty pty;
  SteadyClock clock;
  IscanConfig c;
  c.path = pty.slave;
  c.no_data_timeout_ms = 300;
  IscanTracker tracker(c, clock);
  tracker.start();
  pty.write(std::vector<std::uint8_t>(100, 0x55));  // what a wrong baud rate looks like
  std::vector<TrackerSample> buf(8);
  std::string error;
  for (int i = 0; i < 100 && error.empty(); ++i) {
    try {
      tracker.pull(buf);
    } catch (const RunError& e) {
      error = e.what();
    }
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(
      error,
      pty.slave +
          ": received 100 bytes but no valid ISCAN record in 300 ms (check baud= and words=)");
  tracker.stop();
}

TEST(IscanPty, MissingPortIsBadInput) {
  SteadyClock clock;
  IscanConfig c;
  c.path = "/dev/ttyUSB_persuade_missing";
  IscanTracker tracker(c, clock);
  try {
    tracker.start();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/ttyUSB_persuade_missing: no such serial port"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace persuade::tracker
