#pragma once
// Time in persuade is an integer count of microseconds on a named timeline.
//
// *Device time* is the tracker's own timeline (for ISCAN, record index x
// nominal period, since its records carry no clock). *Host time* is the
// steady clock at arrival. A Clock is injected wherever time is read, so a
// replay at full speed or the demo's fast mode runs on a ManualClock and
// stays consistent across tracker, presenter, store and analysis.
#include <atomic>
#include <cstdint>

namespace persuade {

using TimeUs = std::int64_t;  ///< microseconds

class Clock {
 public:
  virtual ~Clock() = default;
  /// Current time in microseconds. Monotonic non-decreasing. Thread-safe.
  virtual TimeUs now_us() const = 0;
  /// Blocks until now_us() >= deadline (a ManualClock returns immediately
  /// after advancing itself to the deadline).
  virtual void sleep_until_us(TimeUs deadline) = 0;
};

/// std::chrono::steady_clock, in microseconds since an arbitrary epoch.
class SteadyClock final : public Clock {
 public:
  TimeUs now_us() const override;
  void sleep_until_us(TimeUs deadline) override;  // clock_nanosleep(TIMER_ABSTIME)
};

/// A clock that moves only when told to. Thread-safe.
class ManualClock final : public Clock {
 public:
  explicit ManualClock(TimeUs start = 0) : now_(start) {}
  TimeUs now_us() const override { return now_.load(std::memory_order_acquire); }
  void sleep_until_us(TimeUs deadline) override { advance_to(deadline); }
  void advance_by(TimeUs delta) { now_.fetch_add(delta, std::memory_order_acq_rel); }
  /// Moves forward to t; never moves backwards.
  void advance_to(TimeUs t);

 private:
  std::atomic<TimeUs> now_;
};

}  // namespace persuade
