#pragma once
// Positions and rectangles on the subject's screen, shared by the tracker
// (calibration targets), the presenter, the session runner, the store and
// the analysis (pixels, origin top-left, x right, y down), and a position
// in the tracker's own space.
namespace persuade {

struct ScreenPoint {
  double x_px = 0;
  double y_px = 0;
};

/// A position in the tracker's own space (device units: ISCAN's P-CR
/// values, a network tracker's pixels before persuade's calibration, the
/// virtual eye's camera). Not a screen position: only a calibration map
/// turns one into a ScreenPoint, so the two types cannot be mixed up.
struct TrackerPoint {
  double x = 0;
  double y = 0;
};

/// An axis-aligned rectangle: its top-left corner and its size.
struct ScreenRect {
  double x_px = 0;  ///< left edge
  double y_px = 0;  ///< top edge
  double width_px = 0;
  double height_px = 0;
};

}  // namespace persuade
