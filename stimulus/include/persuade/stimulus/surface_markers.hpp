#pragma once
// Surface markers for Pupil Labs Core's surface tracker: four AprilTag
// tag36h11 markers (ids 0-3: top-left, top-right, bottom-right, bottom-left)
// that the presenter draws at the screen's corners when the tracker is
// pupil:// (PresenterConfig::surface_markers), so Pupil Capture can map
// gaze from its world camera onto the screen (docs/tracker.md, "Pupil Labs
// Core"). The bit patterns come from OpenCV's aruco module
// (DICT_APRILTAG_36h11), the same dictionary Pupil's detector uses.
//
// Each marker is 8 x 8 cells (6 x 6 data bits inside a one-cell black
// border) on a white quiet zone of one cell, the zone touching the screen's
// corner; the presenter shrinks a stimulus that would cover one
// (stimulus_rect in presenter.hpp).
//
// Thread safety: plain functions.
#include <array>
#include <cstdint>
#include <vector>

namespace persuade::stimulus {

inline constexpr int kSurfaceMarkerCells = 8;
inline constexpr int kSurfaceMarkerCount = 4;

/// Marker `id`'s cells, row-major from the top, 1 = white. Throws
/// InputError for an id the dictionary does not have.
std::array<std::uint8_t, kSurfaceMarkerCells * kSurfaceMarkerCells> surface_marker_cells(int id);

/// One marker on the screen: its black square's top-left corner and side.
struct SurfaceMarkerPlacement {
  int id = 0;
  int x_px = 0, y_top_px = 0;  ///< top-left origin
  int side_px = 0;             ///< 8 cells
};

/// The four markers of a width x height screen with cells of cell_px.
std::vector<SurfaceMarkerPlacement> surface_marker_layout(int width_px, int height_px,
                                                          int cell_px);

}  // namespace persuade::stimulus
