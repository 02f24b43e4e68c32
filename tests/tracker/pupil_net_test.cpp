// The pupil:// driver against the Pupil Capture emulator through real
// ZeroMQ sockets on 127.0.0.1 (ephemeral ports). As the Gazepoint TCP tests
// do, these wait on counters (every gaze slot is a sample or counted
// missing), never on a guess of how long the machine takes.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "persuade/core/clock.hpp"
#include "persuade/core/error.hpp"
#include "persuade/tracker/lockstep.hpp"
#include "persuade/tracker/pupil_emulator.hpp"
#include "persuade/tracker/pupil_tracker.hpp"
#include "persuade/tracker/sim.hpp"

namespace persuade::tracker {
namespace {

using namespace std::chrono_literals;

struct Capture {
  std::vector<TrackerSample> samples;
  std::vector<Message> messages;
  TrackerStats stats;
  PupilEmulatorSummary emulated;

  std::string message_log() const {
    std::string all;
    for (const auto& m : messages) all += std::to_string(m.host_time_us) + " " + m.text + "\n";
    return all;
  }
  bool has_message(std::string_view prefix) const {
    for (const auto& m : messages) {
      if (m.text.rfind(prefix, 0) == 0) return true;
    }
    return false;
  }
};

Capture run_through_zmq(PupilEmulatorConfig ec) {
  ec.address = {"127.0.0.1", 0};
  SteadyClock clock;
  PupilEmulator emulator(ec, clock);
  std::thread emulation([&] { emulator.run(); });
  PupilConfig c;
  c.address = {"127.0.0.1", emulator.port()};
  c.rate_hz = ec.rate_hz;
  c.realtime_priority = false;
  PupilTracker tracker(c, clock);
  tracker.start();
  Capture cap;
  std::vector<TrackerSample> buf(4096);
  const auto drain = [&] {
    const std::size_t n = tracker.pull(buf);
    cap.samples.insert(cap.samples.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
    for (auto& m : tracker.pull_messages()) cap.messages.push_back(m);
  };
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!emulator.summary().started && std::chrono::steady_clock::now() < give_up) drain();
  emulation.join();  // the emulator has closed its sockets after flushing them
  const auto slots = emulator.summary().records_generated;
  auto last = tracker.stats().records;
  auto quiet_since = std::chrono::steady_clock::now();
  while (tracker.stats().records + tracker.stats().sequence_missing < slots &&
         std::chrono::steady_clock::now() - quiet_since < 500ms &&
         std::chrono::steady_clock::now() < give_up) {
    drain();
    std::this_thread::sleep_for(2ms);
    if (tracker.stats().records != last) {
      last = tracker.stats().records;
      quiet_since = std::chrono::steady_clock::now();
    }
  }
  drain();
  cap.stats = tracker.stats();
  tracker.stop();
  drain();
  cap.emulated = emulator.summary();
  return cap;
}

TEST(PupilZmq, ACleanStreamDeliversEveryGazeOnceInOrderOnThePupilTimeline) {
  PupilEmulatorConfig ec;
  ec.rate_hz = 200;
  ec.seconds = 1;
  const Capture cap = run_through_zmq(ec);
  const PupilEmulatorSummary& e = cap.emulated;
  ASSERT_EQ(e.records_generated, 200);
  EXPECT_EQ(e.records_sent, 200);
  ASSERT_EQ(cap.samples.size(), 200u) << cap.message_log();
  for (std::size_t i = 0; i < cap.samples.size(); ++i) {
    const GazeSample& g = cap.samples[i].gaze;
    ASSERT_EQ(g.index, static_cast<std::int64_t>(i));
    ASSERT_EQ(cap.samples[i].words[3], i);  // the emulator's counter
    ASSERT_EQ(g.device_time_us, std::llround(static_cast<double>(i) * 5000.0));
  }
  EXPECT_EQ(cap.stats.sequence_missing, 0);
  EXPECT_EQ(cap.stats.parse_losses(), 0);
  EXPECT_EQ(cap.stats.clock_jumps, 0);
  EXPECT_TRUE(cap.has_message("tracker_info manufacturer=Pupil_Labs model=Core version=3.5.1"))
      << cap.message_log();
  EXPECT_TRUE(cap.has_message("tracker_clock_sync pupil_time_s="));
}

TEST(PupilZmq, GarbageWrongTypesTruncationAndClockJumpsAreCountedAndEveryOtherGazeArrives) {
  PupilEmulatorConfig ec;
  ec.rate_hz = 1000;
  ec.world_rate_hz = 100;
  ec.seconds = 1.5;
  ec.seed = 11;
  ec.faults.garbage_probability = 0.1;
  ec.faults.truncate_probability = 0.1;
  ec.faults.jumps.push_back({500'000, 1'000'000});
  const Capture cap = run_through_zmq(ec);
  const PupilEmulatorSummary& e = cap.emulated;
  ASSERT_GT(e.messages_truncated, 5);
  ASSERT_GT(e.garbage_runs, 5);
  EXPECT_EQ(static_cast<std::int64_t>(cap.samples.size()), e.records_sent);
  EXPECT_EQ(cap.stats.short_records, e.messages_truncated);
  // Half the garbage is no msgpack, half a msgpack string (a wrong type).
  EXPECT_EQ(cap.stats.garbage_runs, (e.garbage_runs + 1) / 2);
  EXPECT_EQ(cap.stats.malformed_records, e.garbage_runs / 2);
  EXPECT_EQ(cap.stats.garbage_bytes, e.garbage_bytes - 6 * (e.garbage_runs / 2));
  // Index 0 is the first gaze that arrived: gazes lost before it (in a
  // first message that was cut) are not the driver's to count.
  ASSERT_FALSE(cap.samples.empty());
  const std::int64_t first = cap.samples[0].words[3];
  EXPECT_EQ(cap.stats.sequence_missing + first, e.records_truncated);
  EXPECT_EQ(cap.stats.clock_jumps, 1);
  EXPECT_EQ(e.clock_jumps, 1);
  for (std::size_t i = 1; i < cap.samples.size(); ++i) {
    ASSERT_GT(cap.samples[i].gaze.index, cap.samples[i - 1].gaze.index);
    // The jump is taken out: device time stays index x period.
    ASSERT_EQ(cap.samples[i].gaze.device_time_us, cap.samples[i].gaze.index * 1000);
  }
  for (const auto& s : cap.samples) ASSERT_EQ(s.words[3], (s.gaze.index + first) % 16384);
  EXPECT_TRUE(cap.has_message("tracker_parse_loss "));
  EXPECT_TRUE(cap.has_message("tracker_clock_jump count=1"));
}

TEST(PupilZmq, AHangupIsReconnectedAndOnlyTheGazesWithoutASubscriberAreMissing) {
  PupilEmulatorConfig ec;
  ec.rate_hz = 200;
  ec.seconds = 1.5;
  ec.faults.hangups.push_back({400'000, 300'000});
  ec.faults.stalls.push_back({1'100'000, 100'000});
  const Capture cap = run_through_zmq(ec);
  const PupilEmulatorSummary& e = cap.emulated;
  EXPECT_EQ(e.hangups, 1);
  EXPECT_EQ(e.subscriptions, 2);
  EXPECT_EQ(cap.stats.reconnects, 1) << cap.message_log();
  EXPECT_EQ(static_cast<std::int64_t>(cap.samples.size()), e.records_sent);
  EXPECT_EQ(cap.stats.sequence_missing, e.records_during_hangup + e.records_stalled);
  EXPECT_GE(e.records_during_hangup, 60);  // 300 ms at 200 Hz, plus the reconnect
  EXPECT_EQ(e.records_stalled, 20);
  EXPECT_GT(cap.stats.disconnected_us, 250'000);
  for (std::size_t i = 1; i < cap.samples.size(); ++i)
    ASSERT_GT(cap.samples[i].gaze.index, cap.samples[i - 1].gaze.index);
  for (const auto& s : cap.samples) ASSERT_EQ(s.words[3], s.gaze.index % 16384);
  EXPECT_TRUE(cap.has_message("tracker_hangup ") && cap.has_message("tracker_reconnected "))
      << cap.message_log();
}

TEST(PupilZmq, LowConfidenceIsTrackLossAndTheConfidenceIsRecorded) {
  PupilEmulatorConfig ec;
  ec.rate_hz = 200;
  ec.seconds = 0.5;
  // Eyes closed from 100 to 200 ms: the emulated detector reports 0.05.
  struct Blink final : GazeSource {
    ScreenPoint gaze_at(TimeUs t) override {
      if (t >= 100'000 && t < 200'000) return {kNaN, kNaN};
      return {640, 512};
    }
  };
  ec.gaze = std::make_shared<Blink>();
  const Capture cap = run_through_zmq(ec);
  ASSERT_EQ(cap.samples.size(), 100u);
  EXPECT_EQ(cap.stats.track_lost, 20);
  for (const auto& s : cap.samples) {
    const bool lost = (s.gaze.flags & kSampleTrackLost) != 0;
    const double confidence = s.words[2] / 1000.0;
    EXPECT_EQ(lost, confidence < kPupilDefaultConfidence) << s.gaze.index;
    // The sample carries it too (to the store), lost or not.
    EXPECT_DOUBLE_EQ(s.gaze.confidence, confidence) << s.gaze.index;
    if (lost) {
      EXPECT_EQ(s.words[0], 0);
      EXPECT_EQ(s.words[1], 0);
    } else {
      // The virtual eye's own calibration is close at the screen centre.
      EXPECT_NEAR(s.gaze.raw_x, 640, 30);
      EXPECT_NEAR(s.gaze.raw_y, 512, 30);
    }
  }
}

TEST(PupilZmq, ARefusedConnectionAndASilentPortAreOneLineErrors) {
  SteadyClock clock;
  PupilConfig c;
  {
    TcpListener probe({"127.0.0.1", 0});  // a free port, closed again
    c.address = {"127.0.0.1", probe.port()};
  }
  c.realtime_priority = false;
  PupilTracker refused(c, clock);
  try {
    refused.start();
    FAIL() << "started without a server";
  } catch (const RunError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("connection refused"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
  // Something that accepts TCP but does not speak ZeroMQ answers nothing.
  TcpListener silent({"127.0.0.1", 0});
  c.address = {"127.0.0.1", silent.port()};
  c.request_timeout_ms = 300;
  PupilTracker mute(c, clock);
  try {
    mute.start();
    FAIL() << "started against a silent port";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("Pupil Remote did not answer 'SUB_PORT'"),
              std::string::npos)
        << e.what();
  }
}

TEST(PupilZmq, TheProbeFindsPupilRemoteAndNothingWhereNoneListens) {
  PupilEmulatorConfig ec;
  ec.address = {"127.0.0.1", 0};
  SteadyClock clock;
  PupilEmulator emulator(ec, clock);
  std::thread emulation([&] { emulator.run(); });
  EXPECT_EQ(probe_pupil({"127.0.0.1", emulator.port()}, 2000),
            std::optional<std::string>("3.5.1 (persuade emulator)"));
  emulator.request_stop();
  emulation.join();
  EXPECT_EQ(probe_pupil({"127.0.0.1", emulator.port()}, 200), std::nullopt);
}

// Lock step: each advance of the leader's clock sees exactly the gazes of
// the world frames due by then.
TEST(PupilZmq, InLockStepEveryWorldFrameArrivesWithinTheAdvanceThatMadeItDue) {
  LockstepClock clock(1'000'000);
  EmulatedPupilConfig c;
  c.rate_hz = 200;
  c.world_rate_hz = 30;
  c.gaze = std::make_shared<WanderingGaze>(1280, 1024, 3);
  EmulatedPupilTracker tracker(c, clock, &clock);
  tracker.start();
  std::vector<TrackerSample> buf(1024);
  std::int64_t total = 0;
  for (int frame = 1; frame <= 120; ++frame) {
    clock.sleep_until_us(1'000'000 + frame * 16'667);
    total += static_cast<std::int64_t>(tracker.pull(buf));
    ASSERT_EQ(total, pupil_gazes_published_by(frame * 16'667, 200, 30)) << "frame " << frame;
  }
  tracker.stop();
  EXPECT_EQ(tracker.stats().sequence_missing, 0);
  EXPECT_GT(total, 380);
}

}  // namespace
}  // namespace persuade::tracker
