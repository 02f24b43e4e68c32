#pragma once
// Deterministic 60 Hz gaze for the benchmarks: fixations of 150-500 ms with
// 1 px noise, 2-4-sample saccades, and a blink (6 lost samples) about every
// 3 s - the mix the paper's study produces.
#include <random>

#include "persuade/core/gaze.hpp"

namespace persuade::bench {

inline GazeTrace synthetic_gaze(std::size_t samples, unsigned seed = 2008) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_int_distribution<int> fixation_len(9, 30), saccade_len(2, 4), blink(0, 9);
  std::uniform_real_distribution<double> ux(100, 1180), uy(100, 924);
  GazeTrace t;
  t.reserve(samples);
  double x = 640, y = 512;
  std::size_t k = 0;
  const auto time_of = [](std::size_t i) { return static_cast<TimeUs>((i * 1000000 + 30) / 60); };
  while (t.size() < samples) {
    const int n = fixation_len(rng);
    for (int i = 0; i < n && t.size() < samples; ++i, ++k) {
      t.push_back(time_of(k), x + noise(rng), y + noise(rng), 3.0, true);
    }
    if (blink(rng) == 0) {
      for (int i = 0; i < 6 && t.size() < samples; ++i, ++k) {
        t.push_back(time_of(k), kNaN, kNaN, kNaN, false);
      }
    }
    const double nx = ux(rng), ny = uy(rng);
    const int s = saccade_len(rng);
    for (int i = 1; i <= s && t.size() < samples; ++i, ++k) {
      const double a = static_cast<double>(i) / (s + 1);
      t.push_back(time_of(k), x + a * (nx - x), y + a * (ny - y), 3.0, true);
    }
    x = nx;
    y = ny;
  }
  return t;
}

}  // namespace persuade::bench
