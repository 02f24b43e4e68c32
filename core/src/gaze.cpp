#include "persuade/core/gaze.hpp"

namespace persuade {

void GazeTrace::reserve(std::size_t n) {
  time_us.reserve(n);
  x_px.reserve(n);
  y_px.reserve(n);
  pupil.reserve(n);
  valid.reserve(n);
}

void GazeTrace::push_back(TimeUs t, double x, double y, double pupil_value, bool is_valid) {
  time_us.push_back(t);
  x_px.push_back(is_valid ? x : kNaN);
  y_px.push_back(is_valid ? y : kNaN);
  pupil.push_back(pupil_value);
  valid.push_back(is_valid ? 1 : 0);
}

}  // namespace persuade
