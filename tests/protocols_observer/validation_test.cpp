// Virtual observers through the real calibration and validation code
// (tracker/calibration.hpp) and the sim: tracker on a manual clock: the
// validation verdict depends on the observer's own landing error and drift,
// and the population helper makes about 10-20 % fail, as 3 of 21 did in the
// paper.
#include <gtest/gtest.h>

#include "persuade/core/clock.hpp"
#include "persuade/protocols/observer.hpp"
#include "persuade/tracker/calibration.hpp"
#include "persuade/tracker/sim.hpp"

namespace persuade::protocols {
namespace {

// One calibration + validation of the paper's set-up (5 tracker points, 13
// dense, 16 validation within 30 px, 2 redos, 3 attempts); true when accepted.
bool passes_validation(const ObserverParams& params, std::uint64_t validation_seed) {
  const DisplayGeometry display = DisplayGeometry::paper_default();
  VirtualObserver observer(params, display);
  ManualClock clock;
  tracker::SimConfig sim;
  sim.width_px = display.width_px;
  sim.height_px = display.height_px;
  sim.seed = validation_seed;
  tracker::SimTracker tracker(sim, clock, observer.gaze());
  tracker.start();
  tracker::CalibrationConfig config;
  config.display = display;
  config.validation_seed = validation_seed;
  tracker::CalibrationSession session(config, &tracker);
  session.begin(0);
  std::uint64_t shown = 0;
  std::vector<tracker::TrackerSample> buffer(64);
  while (!session.status().finished()) {
    const auto status = session.status();
    const TimeUs now = tracker.device_time_now_us();
    if (status.target_serial != shown) {
      shown = status.target_serial;
      observer.on_target({status.target.x_px, status.target.y_px}, now);
    }
    if (!status.waiting_for_samples && observer.clicks_at(now)) session.click(now);
    clock.advance_by(10'000);
    const std::size_t n = tracker.pull(buffer);
    session.add_samples({buffer.data(), n});
    if (now > 600'000'000) ADD_FAILURE() << "calibration did not finish";
    if (now > 600'000'000) return false;
  }
  return session.result().accepted;
}

TEST(ObserverValidationTest, ATypicalObserverPassesAndAnImpreciseOneFails) {
  ObserverParams typical;
  EXPECT_TRUE(passes_validation(typical, 1));
  ObserverParams imprecise;
  imprecise.target_error_deg = 0.6;  // 24 px SD per axis on the paper's display
  EXPECT_FALSE(passes_validation(imprecise, 1));
  ObserverParams drifting;
  drifting.calibration_drift_deg_per_min = 3;  // the calibration goes stale within a minute
  EXPECT_FALSE(passes_validation(drifting, 1));
}

TEST(ObserverValidationTest, AboutOneInSevenOfThePopulationFailsValidation) {
  const int n = 120;
  const auto population = observer_population(n, 2008);
  int failed = 0;
  for (int i = 0; i < n; ++i) {
    if (!passes_validation(population[static_cast<std::size_t>(i)],
                           1 + static_cast<std::uint64_t>(i)))
      ++failed;
  }
  const double rate = static_cast<double>(failed) / n;
  // The paper: 3 of 21 (14 %). Binomial SD at n = 120 is 3 points.
  EXPECT_GE(rate, 0.08) << failed << " of " << n;
  EXPECT_LE(rate, 0.22) << failed << " of " << n;
}

TEST(ObserverValidationTest, PopulationIsDeterministicBySeed) {
  const auto a = observer_population(5, 1), b = observer_population(5, 1),
             c = observer_population(5, 2);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].target_error_deg, b[i].target_error_deg);
    EXPECT_NE(a[i].seed, c[i].seed);
  }
}

}  // namespace
}  // namespace persuade::protocols
