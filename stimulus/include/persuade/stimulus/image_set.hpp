#pragma once
// Rendering an image set: several meshes (original, Gaussian- and
// persuasion-filtered versions) with one camera and one pair of clip planes,
// so the images line up pixel for pixel, each with its ROI mask. This is what
// `persuade render` runs; the session runner and the demo call it directly.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "persuade/core/camera.hpp"
#include "persuade/stimulus/renderer.hpp"

namespace persuade::stimulus {

/// An ROI argument: a core RoiSpec (sphere:, circle:, rect:, vertices:) or
/// "attribute:NAME<VALUE" / "attribute:NAME>VALUE" (per-vertex attribute of
/// each mesh, e.g. the filter's "dist").
struct RoiArgument {
  std::optional<RoiSpec> spec;
  std::string attribute;
  double threshold = 0;
  bool less = true;
  std::string text;  ///< as given, for messages

  /// Throws InputError naming the accepted forms.
  static RoiArgument parse(std::string_view text);
};

struct ImageSetJob {
  std::vector<std::filesystem::path> inputs;   ///< meshes (any format filter::read_mesh reads)
  std::vector<std::filesystem::path> outputs;  ///< one PNG per input
  /// One mask PNG per input (required when `roi` is set; empty otherwise).
  std::vector<std::filesystem::path> masks;
  std::optional<CameraSpec> camera;  ///< default: default_camera() of the union of all meshes
  int width = 1280, height = 1024;   ///< used when `camera` is unset or size_given
  bool size_given = false;           ///< --size overrides the camera's size
  RenderOptions options;             ///< style, background, light, msaa (camera ignored)
  std::optional<RoiArgument> roi;
};

struct ImageSetEntry {
  std::filesystem::path input, output, mask;
  std::int64_t vertices = 0, faces = 0;
  std::int64_t covered_pixels = 0, roi_pixels = 0;
  double render_ms = 0;
};

struct ImageSetResult {
  CameraSpec camera;  ///< with the near/far planes used for every image
  std::vector<ImageSetEntry> entries;
  std::string gl_renderer;
  int msaa_samples = 0;
};

/// Camera looking at the bounding sphere's centre along -z (from +z, up +y),
/// far enough for the sphere to fill 90 % of the smaller image dimension with
/// a 30-degree vertical field of view.
CameraSpec default_camera(const Vec3& center, double radius, int width, int height);

/// Reads every mesh, renders all images in memory, then writes them (so a
/// failure leaves no output). Throws InputError naming the mesh file for an
/// unreadable mesh, a camera that sees nothing ("<mesh>: the camera sees
/// nothing of the mesh"), an ROI that is not visible ("<mesh>: ROI '<spec>'
/// is not visible from the camera (empty mask)"); RunError for GL problems.
/// `renderer` may be null (one is created for `backend`).
ImageSetResult render_image_set(const ImageSetJob& job, GlBackend backend,
                                Renderer* renderer = nullptr);

}  // namespace persuade::stimulus
