// The emulated ISCAN chain (tracker/lockstep.hpp): gaze -> VirtualEye ->
// ISCAN records on a pty -> the real iscan: driver, in lock step with the
// leader's device clock.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "persuade/tracker/lockstep.hpp"
#include "persuade/tracker/sim.hpp"

namespace pt = persuade::tracker;
using persuade::TimeUs;

namespace {

// A gaze that sweeps the screen deterministically with device time.
class SweepGaze final : public pt::GazeSource {
 public:
  pt::ScreenPoint gaze_at(TimeUs t) override {
    const double s = static_cast<double>(t) / 1e6;
    return {640 + 400 * std::sin(1.3 * s), 512 + 300 * std::cos(0.7 * s)};
  }
};

struct Recorded {
  std::vector<pt::TrackerSample> samples;
  pt::TrackerStats stats;
  std::int64_t sent = 0;
};

// Runs `frames` 60 Hz frames as the leader, pulling after each, like the
// session runner does.
Recorded run_chain(int frames, double noise_px, std::uint64_t seed) {
  pt::LockstepClock clock(1'000'000);
  pt::EmulatedIscanConfig c;
  c.gaze = std::make_shared<SweepGaze>();
  c.noise_px = noise_px;
  c.seed = seed;
  pt::EmulatedIscanTracker chain(c, clock, &clock);
  chain.start();
  Recorded r;
  std::vector<pt::TrackerSample> buffer(256);
  const TimeUs t0 = clock.now_us();
  for (int f = 1; f <= frames; ++f) {
    clock.sleep_until_us(t0 + static_cast<TimeUs>(std::llround(f * 1e6 / 60.0)));
    for (std::size_t n; (n = chain.pull(buffer)) > 0;)
      r.samples.insert(r.samples.end(), buffer.begin(), buffer.begin() + static_cast<long>(n));
  }
  chain.stop();
  for (std::size_t n; (n = chain.pull(buffer)) > 0;)
    r.samples.insert(r.samples.end(), buffer.begin(), buffer.begin() + static_cast<long>(n));
  r.stats = chain.stats();
  r.sent = chain.records_sent();
  return r;
}

}  // namespace

TEST(LockstepChain, EveryFrameSeesExactlyTheRecordsOfItsTimeWithZeroLoss) {
  const int frames = 600;  // 10 s of device time
  const Recorded r = run_chain(frames, 2.0, 7);
  // Record 0 at start plus one per frame; nothing written after the last
  // advance reaches the driver before it stops.
  ASSERT_GE(r.samples.size(), static_cast<std::size_t>(frames + 1));
  EXPECT_EQ(r.stats.sequence_missing, 0);
  EXPECT_EQ(r.stats.parse_losses(), 0);
  EXPECT_EQ(r.stats.queue_overflows, 0);
  EXPECT_EQ(r.stats.suspected_drops, 0);
  for (std::size_t k = 0; k <= static_cast<std::size_t>(frames); ++k) {
    const auto& g = r.samples[k].gaze;
    ASSERT_EQ(g.index, static_cast<std::int64_t>(k));
    EXPECT_EQ(g.device_time_us, std::llround(static_cast<double>(k) * 1e6 / 60.0));
    // Host time: the frame time at which the record arrived = device time
    // + the start time, exactly (the leader waited for it).
    EXPECT_EQ(g.host_time_us, 1'000'000 + g.device_time_us) << "record " << k;
  }
  EXPECT_EQ(static_cast<std::int64_t>(r.samples.size()), r.stats.records);
}

TEST(LockstepChain, SameSeedGivesIdenticalSamplesAndOtherSeedsDiffer) {
  const Recorded a = run_chain(300, 3.0, 11);
  const Recorded b = run_chain(300, 3.0, 11);
  const Recorded c = run_chain(300, 3.0, 12);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  int differ_c = 0;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_EQ(a.samples[i].words, b.samples[i].words) << "record " << i;
    EXPECT_EQ(a.samples[i].gaze.host_time_us, b.samples[i].gaze.host_time_us);
    if (i < c.samples.size() && a.samples[i].words != c.samples[i].words) ++differ_c;
  }
  EXPECT_GT(differ_c, 250);  // eye noise differs with the seed
}

TEST(LockstepChain, RawCoordinatesAreTrackerSpaceNotScreenPixels) {
  const Recorded r = run_chain(60, 0.0, 1);
  SweepGaze gaze;
  pt::VirtualEye eye(1280, 1024, pt::EyeDistortion{}, 0.0, 0.0, 2);
  double distortion_px = 0;
  for (std::size_t k = 0; k < 60; ++k) {
    const auto& g = r.samples[k].gaze;
    const auto screen = gaze.gaze_at(g.device_time_us);
    const auto expected = eye.tracker_space_of(screen);
    // The words carry tenths of a device unit.
    EXPECT_NEAR(g.raw_x, expected.x, 0.051) << k;
    EXPECT_NEAR(g.raw_y, expected.y, 0.051) << k;
    distortion_px += std::hypot(g.raw_x - screen.x_px, g.raw_y - screen.y_px) / 60;
  }
  // The sim: distortion leaves something for the calibration to correct.
  EXPECT_GT(distortion_px, 1.0);
}

// A command byte the leader writes at frame time T acts on the first record
// due after T, under any scheduling: the tracker's 5-point calibration
// captures the gaze of that record, so the fitted mapping - and every raw
// word after it - is fixed by the frame times alone. (The emulator used to
// read commands also while looping, so a byte could land on the next record
// or the one after, depending on which thread ran first; the demo's
// same-seed test caught it under load.)
TEST(LockstepChain, ACommandActsOnTheFirstRecordDueAfterItWasSent) {
  const pt::IscanCommands cmd;
  const double period = 1e6 / 60.0;
  const auto record_time = [&](int k) { return static_cast<TimeUs>(std::llround(k * period)); };
  for (int rep = 0; rep < 3; ++rep) {
    pt::LockstepClock clock(1'000'000);
    pt::EmulatedIscanConfig c;
    c.gaze = std::make_shared<SweepGaze>();
    pt::EmulatedIscanTracker chain(c, clock, &clock);
    chain.start();
    SweepGaze gaze;
    pt::VirtualEye expected(1280, 1024, pt::EyeDistortion{}, 0.0, 0.0, 2);
    std::vector<pt::TrackerSample> samples, buffer(256);
    const TimeUs t0 = clock.now_us();
    for (int f = 1; f <= 90; ++f) {
      clock.sleep_until_us(t0 + record_time(f));
      for (std::size_t n; (n = chain.pull(buffer)) > 0;)
        samples.insert(samples.end(), buffer.begin(), buffer.begin() + static_cast<long>(n));
      if (f % 10 != 0 || f > 50) continue;
      const int point = f / 10 - 1;
      const auto select = static_cast<std::uint8_t>(cmd.select_point_base + point);
      const pt::ScreenPoint next = gaze.gaze_at(record_time(f + 1));
      if (point == 0) {
        chain.send_command(cmd.enter_calibration);
        expected.command(cmd.enter_calibration, next);
      }
      chain.send_command(select);
      chain.send_command(cmd.accept_point);
      expected.command(select, next);
      expected.command(cmd.accept_point, next);
    }
    chain.stop();
    ASSERT_EQ(expected.tracker_calibrations(), 1);
    ASSERT_GE(samples.size(), 91u);
    for (std::size_t k = 52; k <= 90; ++k) {
      const auto& g = samples[k].gaze;
      const auto want = expected.tracker_space_of(gaze.gaze_at(g.device_time_us));
      ASSERT_NEAR(g.raw_x, want.x, 0.051) << "rep " << rep << " record " << k;
      ASSERT_NEAR(g.raw_y, want.y, 0.051) << "rep " << rep << " record " << k;
    }
  }
}
