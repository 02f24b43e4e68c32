#pragma once
// Display geometry and pixel <-> visual-angle conversion.
#include <string>
#include <string_view>

namespace persuade {

/// Visual angle in degrees of a screen position, per axis, about the centre.
struct Degrees {
  double x = 0;
  double y = 0;
};

/// A physical display as the subject sees it.
///
/// Conversion is per-axis atan about the screen centre (not a constant
/// pixels-per-degree factor): deg_x = atan((px - W/2) * mm_per_px_x / D).
struct DisplayGeometry {
  int width_px = 1280;
  int height_px = 1024;
  double width_mm = 337.9;     ///< 17-inch 5:4 panel
  double height_mm = 270.3;
  double distance_mm = 609.6;  ///< 24 inches
  double refresh_hz = 60.0;

  /// The paper's set-up (Kim & Varshney 2008, section 6.2).
  static DisplayGeometry paper_default() { return DisplayGeometry{}; }

  /// Parses "1280x1024px,337.9x270.3mm,609.6mm[,60hz]". Throws InputError
  /// naming the part that is wrong; sizes and distance must be positive.
  static DisplayGeometry parse(std::string_view spec);
  std::string to_string() const;

  double mm_per_px_x() const { return width_mm / width_px; }
  double mm_per_px_y() const { return height_mm / height_px; }

  /// Screen pixel (origin top-left, x right, y down) to degrees about the centre.
  Degrees to_degrees(double x_px, double y_px) const;
  /// Inverse of to_degrees.
  void to_pixels(Degrees d, double& x_px, double& y_px) const;
  /// Angle in degrees between two screen positions, as seen by the eye
  /// (angle between the two view rays).
  double angle_between_deg(double x0, double y0, double x1, double y1) const;
  /// Full horizontal / vertical field of view in degrees.
  double horizontal_fov_deg() const;
  double vertical_fov_deg() const;
  /// Pixels spanned by `deg` degrees at the screen centre, horizontally.
  double pixels_per_degree_at_centre() const;
};

}  // namespace persuade
