#include "persuade/tracker/calibration_points.hpp"

#include <cmath>
#include <random>

namespace persuade::tracker {

std::vector<ScreenPoint> tracker_five_points(int width_px, int height_px, double inset_fraction) {
  const double w = width_px, h = height_px;
  const double left = inset_fraction * w, right = (1 - inset_fraction) * w;
  const double top = inset_fraction * h, bottom = (1 - inset_fraction) * h;
  return {{w / 2, h / 2}, {left, top}, {right, top}, {left, bottom}, {right, bottom}};
}

std::vector<ScreenPoint> dense_thirteen_points(int width_px, int height_px) {
  const double w = width_px, h = height_px;
  std::vector<ScreenPoint> points;
  const double grid[3] = {0.1, 0.5, 0.9};
  const double inner[2] = {0.3, 0.7};
  for (int row = 0; row < 3; ++row) {
    for (double gx : grid) points.push_back({gx * w, grid[row] * h});
    if (row < 2) {
      for (double ix : inner) points.push_back({ix * w, inner[row] * h});
    }
  }
  return points;
}

std::vector<ScreenPoint> random_validation_points(int width_px, int height_px, int count,
                                                  std::uint64_t seed, double margin_fraction,
                                                  double min_spacing_px) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(margin_fraction * width_px,
                                            (1 - margin_fraction) * width_px);
  std::uniform_real_distribution<double> uy(margin_fraction * height_px,
                                            (1 - margin_fraction) * height_px);
  std::vector<ScreenPoint> points;
  while (static_cast<int>(points.size()) < count) {
    ScreenPoint best{};
    // Up to 50 tries for a point far enough from the others, else take the last.
    for (int attempt = 0; attempt < 50; ++attempt) {
      best = {std::round(ux(rng)), std::round(uy(rng))};
      bool spaced = true;
      for (const auto& p : points) {
        if (std::hypot(p.x_px - best.x_px, p.y_px - best.y_px) < min_spacing_px) spaced = false;
      }
      if (spaced) break;
    }
    points.push_back(best);
  }
  return points;
}

}  // namespace persuade::tracker
