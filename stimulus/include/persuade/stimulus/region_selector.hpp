#pragma once
// Interactive region selection (paper §4, Fig. 2): a window showing the mesh
// with an orbit/zoom camera and a screen-space brush whose strokes are
// projected back onto the visible surface to select vertices.
//
// Screen convention: window pixels = image pixels of the camera (window size
// = camera size), origin top-left (core/camera.hpp). The X pointer at integer
// window position (x, y) stands for the pixel centre (x + 0.5, y + 0.5).
//
// A vertex is under the brush when it is visible (its view depth is within
// `depth_tolerance` of the nearest rendered depth over the 3 x 3 pixels
// around its projection, the rule of filter::visible_vertices, but tested
// against the GL depth buffer) and its projection lies within the brush:
// within `radius_px` of the stroke's polyline (circle brush: a disc swept
// along the drag), or inside the dragged rectangle.
//
// Thread safety: run_region_selector must run on the main thread (GLFW).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "persuade/core/camera.hpp"
#include "persuade/core/roi_spec.hpp"
#include "persuade/filter/mesh.hpp"
#include "persuade/stimulus/renderer.hpp"

namespace persuade::stimulus {

enum class SelectTool {
  circle,  ///< left drag paints with a disc of brush_radius_px; wheel resizes it
  rect,    ///< left drag spans a rectangle (corner to corner)
  sphere,  ///< left click on the surface centres a ball; wheel sets its radius
  view     ///< navigation only; wheel zooms
};

/// Window position of every loop iteration, for scripted input in tests.
struct SelectorFrame {
  std::int64_t frame = 0;
  int window_x = 0, window_y = 0;  ///< top-left of the window's client area on the screen
  std::int64_t selected = 0;       ///< vertices selected now
};

struct RegionSelectorOptions {
  CameraSpec camera;  ///< initial view; its size is the window size
  SelectTool tool = SelectTool::circle;
  double brush_radius_px = 20;
  /// Sphere tool radius in mesh units; <= 0 means 5 % of the bounding-box diagonal.
  double sphere_radius = 0;
  /// Visibility slack in mesh units; <= 0 means twice the mean edge length.
  double depth_tolerance = 0;
  std::string title = "persuade select";
  /// Called after every drawn frame (tests send X input from here).
  std::function<void(const SelectorFrame&)> on_frame;
};

struct RegionSelectionResult {
  bool saved = false;        ///< Enter (true) or Escape / window closed (false)
  CameraSpec camera;         ///< the view when the selection was saved
  VertexSelection vertices;  ///< #V, 1 = selected
  /// Set when the selection is exactly the last sphere-tool ball.
  std::optional<RoiSpec> sphere;
  std::int64_t count() const;
};

/// Opens the selection window and runs until Enter or Escape. Throws
/// RunError without an X display or GL 3.3, InputError for an empty mesh.
RegionSelectionResult run_region_selector(const filter::Mesh& mesh,
                                          const RegionSelectorOptions& options);

/// Vertices projected through a camera, with visibility from a depth image.
struct ScreenVertices {
  std::vector<double> u, v;           ///< pixels (core/camera.hpp convention)
  std::vector<std::uint8_t> visible;  ///< depth-tested, inside the image
};

/// Projects every vertex and depth-tests it against `view_depth` (W x H,
/// row 0 at the top, view-direction distance in mesh units, +inf on the
/// background) with the 3 x 3 neighbourhood rule above.
ScreenVertices project_visible_vertices(const filter::Mesh& mesh, const CameraSpec& camera,
                                        const std::vector<float>& view_depth,
                                        double depth_tolerance);

/// Sets selection[i] = value for visible vertices within radius_px of the
/// segment (au, av)-(bu, bv) (a disc when both ends coincide).
void paint_capsule(const ScreenVertices& screen, double au, double av, double bu, double bv,
                   double radius_px, std::uint8_t value, VertexSelection& selection);

/// Sets selection[i] = value for visible vertices inside the rectangle with
/// corners (u0, v0), (u1, v1) (any order).
void paint_rect(const ScreenVertices& screen, double u0, double v0, double u1, double v1,
                std::uint8_t value, VertexSelection& selection);

/// Twice the mean edge length (the default visibility slack).
double default_depth_tolerance(const filter::Mesh& mesh);

}  // namespace persuade::stimulus
