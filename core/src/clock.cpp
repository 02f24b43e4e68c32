#include "persuade/core/clock.hpp"

#include <cerrno>
#include <chrono>
#include <ctime>

namespace persuade {

TimeUs SteadyClock::now_us() const {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void SteadyClock::sleep_until_us(TimeUs deadline) {
  // steady_clock is CLOCK_MONOTONIC on Linux/glibc; sleeping on an absolute
  // deadline does not accumulate drift across a sequence of waits.
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline / 1'000'000);
  ts.tv_nsec = static_cast<long>((deadline % 1'000'000) * 1000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void ManualClock::advance_to(TimeUs t) {
  TimeUs current = now_.load(std::memory_order_acquire);
  while (current < t && !now_.compare_exchange_weak(current, t, std::memory_order_acq_rel)) {
  }
}

}  // namespace persuade
