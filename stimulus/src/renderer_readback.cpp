// The renderer's readback: the background probe, the colour pass's resolve
// and read of the mesh's footprint, the ROI mask and the vertex values.
#include <algorithm>
#include <cmath>
#include <limits>

#include "persuade/stimulus/detail/grey_coverage.hpp"
#include "renderer_impl.hpp"

namespace persuade::stimulus {
namespace detail {
namespace {

// The pixels a mesh inside the box [lo, hi] can touch: the bounding
// rectangle of the projected box corners (the projection of a box wholly in
// front of the eye lies in the hull of its projected corners), widened by a
// pixel for float rounding and clamped to the image. The whole image when a
// corner is not in front of the eye (its projection is unbounded then).
PixelRect footprint(const CameraSpec& camera, const Vec3& lo, const Vec3& hi) {
  const double w = camera.width, h = camera.height;
  double u0 = w, u1 = 0, v0 = h, v1 = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const ProjectedPoint q = camera.project(
        {corner & 1 ? hi.x : lo.x, corner & 2 ? hi.y : lo.y, corner & 4 ? hi.z : lo.z});
    if (!q.in_front) return {0, 0, camera.width, camera.height};
    u0 = std::min(u0, q.u);
    u1 = std::max(u1, q.u);
    v0 = std::min(v0, q.v);
    v1 = std::max(v1, q.v);
  }
  const auto clamp_to = [](double x, double limit) { return int(std::clamp(x, 0.0, limit)); };
  // v runs down from the top row; GL's y runs up from the bottom row.
  return {clamp_to(std::floor(u0) - 1, w), clamp_to(std::floor(h - v1) - 1, h),
          clamp_to(std::ceil(u1) + 1, w), clamp_to(std::ceil(h - v0) + 1, h)};
}

}  // namespace

void read_roi_mask(int width, int height, const VertexSelection* roi_vertices,
                   const RoiSpec* screen_roi, RenderResult& result) {
  std::vector<std::uint8_t> rgba(std::size_t(width) * std::size_t(height) * 4);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  result.roi_mask = Image(width, height, 1);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = rgba.data() + std::size_t(height - 1 - y) * std::size_t(width) * 4;
    for (int x = 0; x < width; ++x) {
      if (src[4 * x + 1] <= 127) continue;  // the pixel centre is not on the mesh
      bool in_roi = false;
      if (roi_vertices != nullptr) {
        in_roi = src[4 * x] > 127;
      } else if (screen_roi->kind == RoiKind::circle) {
        const double du = x + 0.5 - screen_roi->u0, dv = y + 0.5 - screen_roi->v0;
        in_roi = du * du + dv * dv <= screen_roi->radius * screen_roi->radius;
      } else {
        in_roi = x + 0.5 >= screen_roi->u0 && x + 0.5 <= screen_roi->u1 &&
                 y + 0.5 >= screen_roi->v0 && y + 0.5 <= screen_roi->v1;
      }
      result.roi_mask.at(x, y) = in_roi ? 255 : 0;
      result.roi_pixels += in_roi ? 1 : 0;
    }
  }
}

std::vector<float> read_vertex_values(GLuint fbo, int width, int height) {
  const auto pixel_count = std::size_t(width) * std::size_t(height);
  std::vector<std::uint8_t> rgba(pixel_count * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  std::vector<float> out(pixel_count, std::numeric_limits<float>::quiet_NaN());
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = rgba.data() + std::size_t(height - 1 - y) * std::size_t(width) * 4;
    for (int x = 0; x < width; ++x) {
      if (src[4 * x + 2] <= 127) continue;
      out[std::size_t(y) * std::size_t(width) + std::size_t(x)] =
          float(256 * src[4 * x] + src[4 * x + 1]) / 65535.0f;
    }
  }
  return out;
}

}  // namespace detail

using namespace detail;

std::uint8_t Renderer::Impl::background_byte(float gray) {
  if (gray == probed_gray) return probed_byte;
  if (probe_fbo.get() == 0) {
    gl::make_renderbuffer(probe_color, GL_RG8, 1, 1, 1);
    gl::make_framebuffer(probe_fbo, probe_color.get(), 0, 1, 1);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, probe_fbo.get());
  glClearColor(gray, 0.0f, 0.0f, 0.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  std::uint8_t rg[2] = {0, 0};
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, 1, 1, GL_RG, GL_UNSIGNED_BYTE, rg);
  gl::check_error("background probe");
  probed_gray = gray;
  probed_byte = rg[0];
  return probed_byte;
}

void Renderer::Impl::read_colour_pass(const GpuMesh& g, const RenderOptions& o, int samples,
                                      std::uint8_t outside, PhaseClock& clock,
                                      RenderResult& result) {
  const int width = o.camera.width, height = o.camera.height;
  // Only the mesh's footprint is resolved and read back: llvmpipe's
  // resolve costs ~10 ns a pixel, and outside the footprint every sample
  // holds the clear colour, which the split writes as the byte a clear
  // gives (background_byte).
  const PixelRect r =
      samples > 1 ? footprint(o.camera, g.box_lo, g.box_hi) : PixelRect{0, 0, width, height};
  const int block_width = std::max(0, r.x1 - r.x0), block_height = std::max(0, r.y1 - r.y0);
  const bool empty = block_width == 0 || block_height == 0;
  if (samples > 1 && !empty) {
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, targets.resolve_fbo.get());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, targets.ms_fbo.get());
    glBlitFramebuffer(r.x0, r.y0, r.x1, r.y1, r.x0, r.y0, r.x1, r.y1, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);
    clock.done(result.phases.resolve_ms);
  }
  gl::check_error("render");
  grey_coverage.resize(std::size_t(block_width) * std::size_t(block_height) * 2);
  if (!empty) {
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glBindFramebuffer(GL_READ_FRAMEBUFFER,
                      samples > 1 ? targets.resolve_fbo.get() : targets.ms_fbo.get());
    glReadPixels(r.x0, r.y0, block_width, block_height, GL_RG, GL_UNSIGNED_BYTE,
                 grey_coverage.data());
  }
  clock.done(result.phases.readback_ms);
  result.color = Image(width, height, 3);
  result.coverage = Image(width, height, 1);
  result.covered_pixels =
      detail::split_grey_coverage({grey_coverage.data(), r.x0, r.y0, block_width, block_height},
                                  outside, result.color, result.coverage);
  clock.done(result.phases.convert_ms);
}

}  // namespace persuade::stimulus
