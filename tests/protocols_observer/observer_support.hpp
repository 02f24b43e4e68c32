#pragma once
// Helpers for the virtual-observer tests: synthetic stimuli and gaze traces.
#include <cmath>
#include <filesystem>
#include <vector>

#include "persuade/analysis/fixations.hpp"
#include "persuade/core/display.hpp"
#include "persuade/core/gaze.hpp"
#include "persuade/protocols/observer.hpp"
#include "persuade/stimulus/image.hpp"

namespace persuade::testing {

struct Disc {
  double x, y, radius, gray;
};

/// A grey (0.5) image with bright/dark discs: salient spots a person would
/// look at.
inline void write_disc_image(const std::filesystem::path& file, int width, int height,
                             const std::vector<Disc>& discs) {
  stimulus::Image img(width, height, 3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double g = 0.5;
      for (const Disc& d : discs) {
        if (std::hypot(x + 0.5 - d.x, y + 0.5 - d.y) <= d.radius) g = d.gray;
      }
      const auto v = static_cast<std::uint8_t>(std::lround(255 * g));
      for (int c = 0; c < 3; ++c)
        img.pixels[(static_cast<std::size_t>(y) * width + x) * 3 + static_cast<std::size_t>(c)] = v;
    }
  }
  stimulus::write_png(file, img);
}

/// The session-test display: 640 x 512 px on the paper's panel (about
/// 20 px per degree).
inline DisplayGeometry small_display() {
  DisplayGeometry d;
  d.width_px = 640;
  d.height_px = 512;
  return d;
}

/// Gaze of `observer` sampled at `rate_hz` over [from_us, to_us).
inline GazeTrace sample_gaze(const protocols::VirtualObserver& observer, TimeUs from_us,
                             TimeUs to_us, double rate_hz) {
  GazeTrace trace;
  for (std::int64_t i = 0;; ++i) {
    const TimeUs t =
        from_us + static_cast<TimeUs>(std::llround(static_cast<double>(i) * 1e6 / rate_hz));
    if (t >= to_us) break;
    const auto g = observer.gaze_at(t);
    const bool valid = std::isfinite(g.x_px) && std::isfinite(g.y_px);
    trace.push_back(t, valid ? g.x_px : kNaN, valid ? g.y_px : kNaN, kNaN, valid);
  }
  return trace;
}

}  // namespace persuade::testing
