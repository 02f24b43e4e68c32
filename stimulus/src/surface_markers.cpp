// AprilTag surface markers (surface_markers.hpp), from OpenCV's aruco module.
#include "persuade/stimulus/surface_markers.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include "persuade/core/error.hpp"
#include "persuade/stimulus/presenter.hpp"

namespace persuade::stimulus {

std::array<std::uint8_t, kSurfaceMarkerCells * kSurfaceMarkerCells> surface_marker_cells(int id) {
  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  if (id < 0 || id >= dictionary->bytesList.rows)
    throw InputError("surface marker id " + std::to_string(id) + " is not in tag36h11");
  cv::Mat image;  // one pixel per cell
  cv::aruco::drawMarker(dictionary, id, kSurfaceMarkerCells, image, 1);
  std::array<std::uint8_t, kSurfaceMarkerCells * kSurfaceMarkerCells> cells{};
  for (int r = 0; r < kSurfaceMarkerCells; ++r) {
    for (int c = 0; c < kSurfaceMarkerCells; ++c)
      cells[static_cast<std::size_t>(r * kSurfaceMarkerCells + c)] = image.at<std::uint8_t>(r, c) > 127 ? 1 : 0;
  }
  return cells;
}

std::vector<SurfaceMarkerPlacement> surface_marker_layout(int width_px, int height_px,
                                                          int cell_px) {
  const int side = kSurfaceMarkerCells * cell_px;
  const int near = cell_px;                         // inside the quiet zone
  const int far_x = width_px - cell_px - side, far_y = height_px - cell_px - side;
  return {{0, near, near, side}, {1, far_x, near, side}, {2, far_x, far_y, side},
          {3, near, far_y, side}};
}

ScreenRect stimulus_rect(const PresenterConfig& config, int image_width, int image_height) {
  const int w = config.width_px, h = config.height_px;
  const ScreenRect centred{(w - image_width) / 2.0, (h - image_height) / 2.0,
                           static_cast<double>(image_width), static_cast<double>(image_height)};
  if (!config.surface_markers || image_width <= 0 || image_height <= 0) return centred;
  // A centred image leaves the corner squares free when it is narrower or
  // lower than the screen less two squares.
  const int corner = (kSurfaceMarkerCells + 2) * config.surface_marker_cell_px;
  const int free_w = w - 2 * corner, free_h = h - 2 * corner;
  if (image_width <= free_w || image_height <= free_h) return centred;
  if (free_w < 1 && free_h < 1) return centred;  // a screen too small for markers and image
  const double sx = static_cast<double>(free_w) / image_width;
  const double sy = static_cast<double>(free_h) / image_height;
  int dw = 0, dh = 0;
  if (sx >= sy) {
    dw = free_w;
    dh = std::max(1, static_cast<int>(std::lround(image_height * sx)));
  } else {
    dh = free_h;
    dw = std::max(1, static_cast<int>(std::lround(image_width * sy)));
  }
  return {static_cast<double>((w - dw) / 2), static_cast<double>((h - dh) / 2),
          static_cast<double>(dw), static_cast<double>(dh)};
}

}  // namespace persuade::stimulus
