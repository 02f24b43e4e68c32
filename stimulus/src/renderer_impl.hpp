#pragma once
// The renderer's private state and what its source files share: shaders
// (renderer_shaders.cpp), GL resources (renderer_resources.cpp), drawing
// (renderer_draw.cpp), readback (renderer_readback.cpp); the public calls
// are in renderer.cpp.
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "gl.hpp"
#include "persuade/filter/mesh.hpp"
#include "persuade/stimulus/curvature_tensor.hpp"
#include "persuade/stimulus/renderer.hpp"

namespace persuade::stimulus {
namespace detail {

enum ShadeVariant { kLambertSmooth, kLambertFlat, kLines, kShadeVariants };

/// The shaded pass's program for o's style and shading.
ShadeVariant shade_variant(const RenderOptions& o);

struct GpuMesh {
  filter::Mesh mesh;  // kept for contour data and ROI checks
  gl::VertexArray vao;
  gl::Buffer positions, normals, indices, roi, contour;
  GLsizei index_count = 0;
  Vec3 center;
  Vec3 box_lo, box_hi;  // axis-aligned bounding box, for the screen footprint
  double radius = 0;
  double diagonal = 0;
  bool closed_outward = false;             // MeshDiagnostics::closed_and_outward
  std::vector<VertexCurvature> curvature;  // computed on first contour render
};

struct Targets {
  int width = 0, height = 0, samples = 0;
  gl::Framebuffer ms_fbo, resolve_fbo, mask_fbo;
  gl::Renderbuffer ms_color, ms_depth, resolve_color, mask_color, mask_depth;
};

void upload_floats(GLuint buffer, const std::vector<float>& data, GLenum usage);
void attribute(GLuint location, GLuint buffer, GLint components);

// Multisample counts the driver offers for the GL_RG8 colour target,
// ascending (ARB_internalformat_query, core in 4.2 and offered by Mesa in
// 3.3 contexts); without the query, the powers of two up to GL_MAX_SAMPLES.
std::vector<int> supported_sample_counts();

inline Vec3 view_forward(const CameraSpec& camera) {
  return normalized(camera.target - camera.eye);
}

// Pixels [x0, x1) x [y0, y1) in GL window coordinates (y up).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// Wall time of the colour pass's phases for RenderOptions::time_phases: each
// phase ends in a glFinish (benchmarks only: the finishes cost overlap).
class PhaseClock {
 public:
  explicit PhaseClock(bool on) : on_(on) {}
  // Ends a phase; its milliseconds go to `ms`.
  void done(double& ms) {
    if (!on_) return;
    glFinish();
    const auto now = std::chrono::steady_clock::now();
    ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
  }

 private:
  bool on_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

/// Reads the mask pass (red = ROI, green = covered) from the bound read
/// framebuffer into result.roi_mask and result.roi_pixels: the ROI is the
/// selected vertices, or else the screen circle or rectangle, on covered pixels.
void read_roi_mask(int width, int height, const VertexSelection* roi_vertices,
                   const RoiSpec* screen_roi, RenderResult& result);

/// Reads the value pass from `fbo`: one value in [0, 1] per pixel, row 0 at
/// the top, NaN where the mesh does not cover the pixel centre.
std::vector<float> read_vertex_values(GLuint fbo, int width, int height);

}  // namespace detail

struct Renderer::Impl {
  std::unique_ptr<GlContext> context;
  gl::Program shade_programs[detail::kShadeVariants], mask_program, value_program;
  std::vector<std::unique_ptr<detail::GpuMesh>> meshes;
  detail::Targets targets;
  std::vector<std::uint8_t> grey_coverage;  // readback of the colour pass, reused
  std::vector<int> sample_counts;           // multisample counts of GL_RG8, ascending

  gl::Framebuffer probe_fbo;  // 1x1 GL_RG8, for background_byte
  gl::Renderbuffer probe_color;
  float probed_gray = -1;
  std::uint8_t probed_byte = 0;

  // Shaders (renderer_shaders.cpp).
  void build_programs();

  // GL resources (renderer_resources.cpp).
  // The count the driver allocates for `requested` samples: the smallest it
  // supports at or above the request (Mesa's rule; llvmpipe offers only 4,
  // so 2 and 3 render as 4), the largest above that, 1 for <= 1.
  int samples_for(int requested) const;
  void ensure_targets(int width, int height, int samples);
  void upload_contours(detail::GpuMesh& g, const CameraSpec& camera);
  void upload_roi(detail::GpuMesh& g, const VertexSelection* roi);

  // Drawing (renderer_draw.cpp).
  void set_common_uniforms(GLuint program, const RenderOptions& o, double near_z, double far_z);
  void set_shading_uniforms(const RenderOptions& o);
  // The shaded image: multisampled, resolved into a single-sample buffer,
  // read back as grey + coverage (read_colour_pass).
  void draw_colour_pass(detail::GpuMesh& g, const RenderOptions& o, int samples,
                        RenderResult& result);
  RenderResult render(detail::GpuMesh& g, const RenderOptions& o,
                      const VertexSelection* roi_vertices, const RoiSpec* screen_roi);
  std::vector<float> render_values(detail::GpuMesh& g, const RenderOptions& o,
                                   std::span<const float> values);

  // Readback (renderer_readback.cpp).
  // The byte the driver's clear writes for `gray` into a GL_RG8 target
  // (its float to unorm rounding), asked once per gray level.
  std::uint8_t background_byte(float gray);
  // Resolves and reads back the colour pass drawn into targets.ms_fbo, into
  // result.color, result.coverage and result.covered_pixels.
  void read_colour_pass(const detail::GpuMesh& g, const RenderOptions& o, int samples,
                        std::uint8_t outside, detail::PhaseClock& clock, RenderResult& result);
};

}  // namespace persuade::stimulus
