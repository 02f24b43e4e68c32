// Sessions paced by the steady clock, as a real one is: the emulated ISCAN
// chain in real time (no lock step) and a virtual subject. Device time comes
// from the samples, so nothing may happen on the screen before the first
// one (a virtual subject told of a target at host time would wait for it
// for hours of device time: `persuade demo --realtime` stalled so).
// Labelled `timing`: these run on the wall clock.
#include <gtest/gtest.h>

#include <algorithm>

#include "persuade/core/clock.hpp"
#include "persuade/store/store_reader.hpp"
#include "persuade/protocols/observer.hpp"
#include "persuade/protocols/session.hpp"
#include "persuade/tracker/lockstep.hpp"
#include "small_study.hpp"
#include "test_support.hpp"

using namespace persuade;
using namespace persuade::protocols;
using persuade::testing::TempDir;

namespace {

class RealTimeSessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    protocol_ = persuade::testing::write_small_study(dir_.path(), "realtime-test");
  }

  TempDir dir_;
  Protocol protocol_;
};

}  // namespace

TEST_F(RealTimeSessionTest, EveryEventIsStampedOnTheSamplesDeviceTime) {
  SteadyClock clock;
  auto subject = make_rehearsal_observer(protocol_.display, 7);
  tracker::EmulatedIscanConfig ec;
  ec.width_px = 640;
  ec.height_px = 512;
  ec.gaze = subject->gaze();
  tracker::EmulatedIscanTracker chain(ec, clock, nullptr);
  SessionOptions o;
  o.subject = "R01";
  o.fullscreen = false;
  o.clock = &clock;
  o.tracker = &chain;
  o.tracker_uri = "iscan:" + chain.pty_path() + "?rate=60 (in-process emulator, real time)";
  o.virtual_subject = subject.get();
  o.headless = true;
  const SessionOutcome out = run_session(protocol_, o);
  chain.stop();
  EXPECT_FALSE(out.excluded) << out.exclusion_reason;
  EXPECT_EQ(out.trials_completed, 13);

  const store::StoreReader reader(dir_ / "study.sqlite");
  const auto sessions = reader.sessions("R01");
  ASSERT_EQ(sessions.size(), 1u);
  const auto samples = reader.raw_samples(sessions[0].id);
  ASSERT_FALSE(samples.empty());
  const TimeUs first = samples.front().device_time_us, last = samples.back().device_time_us;
  const auto messages = reader.messages(sessions[0].id);
  ASSERT_FALSE(messages.empty());
  EXPECT_NE(messages.front().message.text.find("session_start"), std::string::npos);
  for (const auto& m : messages) {
    // Within a couple of frames of the samples' span (host-to-device
    // offsets are estimated from the arrival times).
    EXPECT_GE(m.message.device_time_us, first - 50'000) << m.message.text;
    EXPECT_LE(m.message.device_time_us, last + 50'000) << m.message.text;
  }
  for (const auto& t : reader.complete_trials()) {
    EXPECT_GE(t.onset_device_us, first);
    EXPECT_LE(t.onset_device_us, last);
  }
}
