#include "persuade/core/display.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"

namespace persuade {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Parses "AxBunit" into two positive numbers.
void parse_pair(std::string_view part, std::string_view unit, double& a, double& b) {
  const std::string what = "display spec '" + std::string(part) + "'";
  if (part.size() <= unit.size() || part.substr(part.size() - unit.size()) != unit) {
    throw InputError(what + ": expected WIDTHxHEIGHT" + std::string(unit));
  }
  part.remove_suffix(unit.size());
  const auto x = part.find('x');
  if (x == std::string_view::npos) {
    throw InputError(what + ": expected WIDTHxHEIGHT" + std::string(unit));
  }
  a = text::require_double(part.substr(0, x), what);
  b = text::require_double(part.substr(x + 1), what);
  if (!(a > 0) || !(b > 0) || !std::isfinite(a) || !std::isfinite(b)) {
    throw InputError(what + ": sizes must be positive");
  }
}

double parse_suffixed(std::string_view part, std::string_view unit) {
  const std::string what = "display spec '" + std::string(part) + "'";
  if (part.size() <= unit.size() || part.substr(part.size() - unit.size()) != unit) {
    throw InputError(what + ": expected a number followed by '" + std::string(unit) + "'");
  }
  const double v = text::require_double(part.substr(0, part.size() - unit.size()), what);
  if (!(v > 0) || !std::isfinite(v)) throw InputError(what + ": must be positive");
  return v;
}

}  // namespace

DisplayGeometry DisplayGeometry::parse(std::string_view spec) {
  const auto parts = text::split(text::trim(spec), ',');
  if (parts.size() < 3 || parts.size() > 4) {
    throw InputError("display spec '" + std::string(spec) +
                     "': expected WxHpx,WxHmm,Dmm[,Rhz] (e.g. 1280x1024px,337.9x270.3mm,609.6mm)");
  }
  DisplayGeometry g;
  double w = 0, h = 0;
  parse_pair(text::trim(parts[0]), "px", w, h);
  if (w != std::floor(w) || h != std::floor(h)) {
    throw InputError("display spec '" + std::string(parts[0]) + "': pixel sizes must be integers");
  }
  g.width_px = static_cast<int>(w);
  g.height_px = static_cast<int>(h);
  parse_pair(text::trim(parts[1]), "mm", g.width_mm, g.height_mm);
  g.distance_mm = parse_suffixed(text::trim(parts[2]), "mm");
  if (parts.size() == 4) g.refresh_hz = parse_suffixed(text::to_lower(text::trim(parts[3])), "hz");
  return g;
}

std::string DisplayGeometry::to_string() const {
  std::ostringstream os;
  os.precision(12);
  os << width_px << 'x' << height_px << "px," << width_mm << 'x' << height_mm << "mm,"
     << distance_mm << "mm," << refresh_hz << "hz";
  return os.str();
}

Degrees DisplayGeometry::to_degrees(double x_px, double y_px) const {
  const double dx = (x_px - 0.5 * width_px) * mm_per_px_x();
  const double dy = (y_px - 0.5 * height_px) * mm_per_px_y();
  return {std::atan(dx / distance_mm) * kRadToDeg, std::atan(dy / distance_mm) * kRadToDeg};
}

void DisplayGeometry::to_pixels(Degrees d, double& x_px, double& y_px) const {
  x_px = 0.5 * width_px + std::tan(d.x / kRadToDeg) * distance_mm / mm_per_px_x();
  y_px = 0.5 * height_px + std::tan(d.y / kRadToDeg) * distance_mm / mm_per_px_y();
}

double DisplayGeometry::angle_between_deg(double x0, double y0, double x1, double y1) const {
  const double ax = (x0 - 0.5 * width_px) * mm_per_px_x();
  const double ay = (y0 - 0.5 * height_px) * mm_per_px_y();
  const double bx = (x1 - 0.5 * width_px) * mm_per_px_x();
  const double by = (y1 - 0.5 * height_px) * mm_per_px_y();
  const double d = distance_mm;
  // Angle between view rays (ax, ay, d) and (bx, by, d); atan2 of |a x b|
  // and a.b stays accurate for tiny angles, unlike acos.
  const double cx = ay * d - d * by;
  const double cy = d * bx - ax * d;
  const double cz = ax * by - ay * bx;
  const double cross_norm = std::sqrt(cx * cx + cy * cy + cz * cz);
  const double dot = ax * bx + ay * by + d * d;
  return std::atan2(cross_norm, dot) * kRadToDeg;
}

double DisplayGeometry::horizontal_fov_deg() const {
  return 2.0 * std::atan(0.5 * width_mm / distance_mm) * kRadToDeg;
}

double DisplayGeometry::vertical_fov_deg() const {
  return 2.0 * std::atan(0.5 * height_mm / distance_mm) * kRadToDeg;
}

double DisplayGeometry::pixels_per_degree_at_centre() const {
  return std::tan(1.0 / kRadToDeg) * distance_mm / mm_per_px_x();
}

}  // namespace persuade
