// Calibration + validation against the sim: backend, driven headless.
#include <gtest/gtest.h>

#include <cmath>

#include "persuade/core/clock.hpp"
#include "persuade/core/display.hpp"
#include "persuade/tracker/calibration.hpp"
#include "persuade/tracker/sim.hpp"

namespace persuade::tracker {
namespace {

struct SimRig {
  ManualClock clock;
  std::shared_ptr<SteerableGaze> eye = std::make_shared<SteerableGaze>(ScreenPoint{640, 512});
  std::unique_ptr<SimTracker> tracker;

  explicit SimRig(double noise_px = 0, double loss = 0, double distortion = 1,
                  std::uint64_t seed = 7) {
    SimConfig c;
    c.noise_px = noise_px;
    c.loss_probability = loss;
    c.distortion.strength = distortion;
    c.seed = seed;
    tracker = std::make_unique<SimTracker>(c, clock, eye);
    tracker->start();
  }
};

CalibrationResult calibrate(SimRig& rig, CalibrationConfig config = {},
                            std::function<ScreenPoint(const CalibrationStatus&)> aim = {}) {
  CalibrationSession session(config, rig.tracker.get());
  HeadlessRunOptions options;
  options.aim = std::move(aim);
  run_headless_calibration(session, *rig.tracker, *rig.eye, rig.clock, options);
  return session.result();
}

TEST(QuadraticMap, FitRecoversAnExactSecondOrderMapping) {
  std::vector<TrackerPoint> raw;
  std::vector<ScreenPoint> screen;
  for (const auto& p : dense_thirteen_points(1280, 1024)) {
    raw.push_back({p.x_px * 0.4 + 17, p.y_px * 0.5 - 3});
    const double u = raw.back().x, v = raw.back().y;
    screen.push_back({3 + 2.5 * u - 0.1 * v + 1e-3 * u * v + 2e-4 * u * u,
                      -7 + 0.05 * u + 2 * v - 5e-4 * v * v});
  }
  const QuadraticMap m = fit_quadratic_map(raw, screen);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const ScreenPoint p = m.apply(raw[i].x, raw[i].y);
    EXPECT_NEAR(p.x_px, screen[i].x_px, 1e-8);
    EXPECT_NEAR(p.y_px, screen[i].y_px, 1e-8);
  }
  const QuadraticMap back = QuadraticMap::from_json(m.to_json(), {});
  const ScreenPoint a = m.apply(123, 456), b = back.apply(123, 456);
  EXPECT_DOUBLE_EQ(a.x_px, b.x_px);
  EXPECT_DOUBLE_EQ(a.y_px, b.y_px);
}

TEST(QuadraticMap, FromJsonNamesTheBadField) {
  try {
    QuadraticMap::from_json(R"({"type":"quadratic","centre":[1],"scale":1,"cx":[],"cy":[]})",
                            SourceLocation{"cal.json", {}, {}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "cal.json: calibration: \"centre\" must be [x, y]");
  }
}

TEST(QuadraticMap, DegeneratePointsAreRefused) {
  const std::vector<TrackerPoint> raw(13, TrackerPoint{5, 5});
  const std::vector<ScreenPoint> screen = dense_thirteen_points(1280, 1024);
  EXPECT_THROW(fit_quadratic_map(raw, screen), RunError);
}

TEST(SimEye, DistortionLiesOutsideTheQuadraticFitsClass) {
  // Fitting the noise-free tracker output at the 13 points and checking a
  // dense grid: a quadratic cannot be exact, but is far better than none.
  VirtualEye eye(1280, 1024, EyeDistortion{}, 0, 0, 1);
  std::vector<TrackerPoint> raw;
  const std::vector<ScreenPoint> screen = dense_thirteen_points(1280, 1024);
  for (const auto& p : screen) raw.push_back(eye.tracker_space_of(p));
  const QuadraticMap m = fit_quadratic_map(raw, screen);
  double max_fit = 0, max_raw = 0;
  for (double x = 128; x <= 1152; x += 64) {
    for (double y = 102; y <= 922; y += 64) {
      const TrackerPoint r = eye.tracker_space_of({x, y});
      const ScreenPoint f = m.apply(r.x, r.y);
      max_fit = std::max(max_fit, std::hypot(f.x_px - x, f.y_px - y));
      max_raw = std::max(max_raw, std::hypot(r.x - x, r.y - y));
    }
  }
  EXPECT_GT(max_fit, 0.5);          // never exact
  EXPECT_GT(max_raw, 3 * max_fit);  // but the fit removes most of the distortion
}

TEST(Calibration, NoiseFreeSimValidatesBelowAQuarterDegree) {
  SimRig rig;
  const CalibrationResult r = calibrate(rig);
  ASSERT_TRUE(r.accepted) << r.exclusion_reason;
  EXPECT_EQ(r.attempts, 1);
  EXPECT_EQ(rig.tracker->eye().tracker_calibrations(), 1);  // step 1 ran on the tracker
  ASSERT_EQ(r.validation.size(), 16u);
  ASSERT_EQ(r.dense.size(), 13u);
  for (const auto& v : r.validation) {
    EXPECT_LT(v.accuracy_deg, 0.25) << "point " << v.index;
    EXPECT_NEAR(v.data_loss, 0.0, 1e-12);
    EXPECT_TRUE(v.passed);
  }
  EXPECT_LT(r.max_accuracy_deg, 0.25);
  EXPECT_GT(r.max_residual_px, 0.0);  // the distortion is outside the fit's class
}

TEST(Calibration, RealisticNoisePassesTheThirtyPixelRule) {
  // 8 px SD per axis (~0.2 deg) eye noise and 2 % track loss.
  SimRig rig(8.0, 0.02);
  const CalibrationResult r = calibrate(rig);
  ASSERT_TRUE(r.accepted) << r.exclusion_reason;
  for (const auto& v : r.validation) {
    EXPECT_LE(v.accuracy_px, 30.0);
    // Precision reflects the noise: SD of 2-D noise ~ sqrt(2) x 8 px.
    EXPECT_NEAR(v.sd_px, std::sqrt(2.0) * 8.0, 5.0);
    EXPECT_NEAR(v.rms_s2s_px, 2 * 8.0, 7.0);  // successive independent samples: sqrt(2) x SD
    EXPECT_GE(v.data_loss, 0.0);
    EXPECT_LE(v.data_loss, 0.3);
  }
}

TEST(Calibration, LookingOffTheDensePointsFailsValidationAndExcludes) {
  SimRig rig;
  CalibrationConfig config;
  config.max_attempts = 2;
  const CalibrationResult r = calibrate(rig, config, [](const CalibrationStatus& st) {
    ScreenPoint p = st.target;
    if (st.phase == CalibrationPhase::dense_points) p.x_px += 60, p.y_px -= 40;
    return p;
  });
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(r.excluded);
  EXPECT_EQ(r.attempts, 2);
  EXPECT_NE(r.exclusion_reason.find("calibration failed 2 times; last: validation point"),
            std::string::npos)
      << r.exclusion_reason;
  EXPECT_GT(r.max_accuracy_px, 30.0);
}

TEST(Calibration, ASingleBadValidationPointIsRedoneAlone) {
  SimRig rig;
  int looks_at_point_3 = 0;
  const CalibrationResult r = calibrate(rig, {}, [&](const CalibrationStatus& st) {
    ScreenPoint p = st.target;
    // The subject looks away at validation point 3 the first time only.
    if (st.phase == CalibrationPhase::validation && st.point_index == 3 &&
        looks_at_point_3++ == 0) {
      p.x_px += 80;
    }
    return p;
  });
  ASSERT_TRUE(r.accepted) << r.exclusion_reason;
  EXPECT_EQ(r.attempts, 1);
  EXPECT_EQ(r.validation[3].redos, 1);
  EXPECT_EQ(looks_at_point_3, 2);
  for (const auto& v : r.validation) {
    if (v.index != 3) {
      EXPECT_EQ(v.redos, 0);
    }
  }
}

TEST(Calibration, OperatorCanRedoAPointAfterAcceptance) {
  SimRig rig;
  CalibrationSession session(CalibrationConfig{}, rig.tracker.get());
  run_headless_calibration(session, *rig.tracker, *rig.eye, rig.clock);
  ASSERT_EQ(session.status().phase, CalibrationPhase::accepted);
  session.redo_point(5);
  EXPECT_EQ(session.status().phase, CalibrationPhase::validation);
  EXPECT_EQ(session.status().point_index, 5);
  EXPECT_DOUBLE_EQ(session.status().target.x_px, session.validation_points()[5].x_px);
  // Drive the redo by hand: look, wait a second, click at the last sample.
  std::vector<TrackerSample> buf(256);
  rig.eye->look_at(session.status().target, rig.tracker->device_time_now_us());
  const TimeUs until = rig.tracker->device_time_now_us() + 1'000'000;
  TimeUs last_sample_us = 0;
  while (rig.tracker->device_time_now_us() < until) {
    rig.clock.advance_by(10'000);
    const std::size_t n = rig.tracker->pull(buf);
    if (n > 0) last_sample_us = buf[n - 1].gaze.device_time_us;
    session.add_samples(std::span<const TrackerSample>(buf.data(), n));
  }
  session.click(last_sample_us);
  EXPECT_EQ(session.status().phase, CalibrationPhase::accepted);
  EXPECT_EQ(session.result().validation[5].redos, 1);
  EXPECT_THROW(session.redo_point(16), InputError);
}

TEST(Calibration, NoUsableSamplesAsksAgainThenFails) {
  SimRig rig(0, 1.0);  // the track is always lost
  CalibrationConfig config;
  config.max_attempts = 1;
  CalibrationSession session(config, rig.tracker.get());
  run_headless_calibration(session, *rig.tracker, *rig.eye, rig.clock);
  EXPECT_TRUE(session.result().excluded);
  EXPECT_EQ(
      session.result().exclusion_reason,
      "calibration failed 1 times; last: point 1 of dense_points: no usable samples in 5 tries");
}

/// Records the command bytes a session sends.
class CommandLog final : public Tracker {
 public:
  void start() override {}
  void stop() override {}
  std::size_t pull(std::span<TrackerSample>) override { return 0; }
  std::vector<Message> pull_messages() override { return {}; }
  void send_command(std::uint8_t b) override { bytes.push_back(b); }
  Capabilities capabilities() const override {
    Capabilities c;
    c.accepts_calibration_commands = true;
    return c;
  }
  TrackerStats stats() const override { return {}; }
  std::vector<std::uint8_t> bytes;
};

TEST(Calibration, StepOneSendsTheConfiguredCommandBytesInTrackerOrder) {
  CommandLog log;
  CalibrationConfig config;
  config.commands.enter_calibration = 0x93;
  config.commands.select_point_base = 0x98;
  config.commands.accept_point = 0x97;
  CalibrationSession session(config, &log);
  session.begin(0);
  const auto five = tracker_five_points(1280, 1024);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(session.status().phase, CalibrationPhase::tracker_points);
    EXPECT_DOUBLE_EQ(session.status().target.x_px, five[static_cast<std::size_t>(i)].x_px);
    session.click(1000 * (i + 1));
  }
  EXPECT_EQ(session.status().phase, CalibrationPhase::dense_points);
  EXPECT_EQ(log.bytes, (std::vector<std::uint8_t>{0x93, 0x98, 0x97, 0x99, 0x97, 0x9a, 0x97, 0x9b,
                                                  0x97, 0x9c, 0x97}));
}

TEST(Calibration, ValidationPointsAreSeededAndInsideTheMargins) {
  const auto a = random_validation_points(1280, 1024, 16, 42);
  const auto b = random_validation_points(1280, 1024, 16, 42);
  const auto c = random_validation_points(1280, 1024, 16, 43);
  ASSERT_EQ(a.size(), 16u);
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_DOUBLE_EQ(a[i].x_px, b[i].x_px);
    EXPECT_GE(a[i].x_px, 128);
    EXPECT_LE(a[i].x_px, 1152);
    EXPECT_GE(a[i].y_px, 102.4);
    EXPECT_LE(a[i].y_px, 921.6);
    differs = differs || a[i].x_px != c[i].x_px;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace persuade::tracker
