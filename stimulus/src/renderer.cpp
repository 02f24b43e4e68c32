// The renderer's public calls: style and light names, camera framing, and
// Renderer's entry points over its Impl.
#include "persuade/stimulus/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"
#include "renderer_impl.hpp"

namespace persuade::stimulus {

RenderStyle parse_render_style(std::string_view name) {
  if (name == "lambert") return RenderStyle::lambert;
  if (name == "contours") return RenderStyle::contours;
  if (name == "silhouette") return RenderStyle::silhouette;
  std::string message =
      "unknown style '" + std::string(name) + "' (expected lambert, contours or silhouette";
  const std::string hint = text::nearest(name, {"lambert", "contours", "silhouette"});
  if (!hint.empty()) message += "; did you mean '" + hint + "'?";
  throw InputError(message + ")");
}

LightSpec parse_light(std::string_view text) {
  LightSpec light;
  if (text == "head" || text == "headlight") return light;
  const auto v = text::require_doubles(text, 3, "--light (head or x,y,z)");
  light.headlight = false;
  light.direction = {v[0], v[1], v[2]};
  if (norm(light.direction) <= 0) throw InputError("--light: direction must not be zero");
  return light;
}

std::string_view to_string(RenderStyle style) {
  switch (style) {
    case RenderStyle::lambert:
      return "lambert";
    case RenderStyle::contours:
      return "contours";
    case RenderStyle::silhouette:
      return "silhouette";
  }
  return "lambert";
}

void bounding_sphere(const filter::Vertices& V, Vec3& center, double& radius) {
  if (V.rows() == 0) {
    center = {};
    radius = 0;
    return;
  }
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  center = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  radius = 0.5 * (hi - lo).norm();
}

void choose_clip_planes(const CameraSpec& camera, const Vec3& center, double radius, double& near_z,
                        double& far_z) {
  const double d = dot(center - camera.eye, detail::view_forward(camera));
  const double r = std::max(radius, 1e-9 * std::max(1.0, std::abs(d)));
  far_z = camera.far_plane ? *camera.far_plane : (d + r) * 1.01 + 1e-6 * r;
  if (camera.ortho_height) {
    near_z = camera.near_plane ? *camera.near_plane : d - r - 0.01 * r;
    return;
  }
  if (far_z <= 0) throw InputError("the camera sees nothing: the mesh is behind the camera");
  near_z = camera.near_plane ? *camera.near_plane : std::max((d - r) * 0.99, far_z * 1e-4);
}

Renderer::Renderer(GlBackend backend) : impl_(std::make_unique<Impl>()) {
  impl_->context = create_offscreen_context(backend);
  impl_->build_programs();
  impl_->sample_counts = detail::supported_sample_counts();
  gl::check_error("renderer setup");
}

Renderer::~Renderer() {
  if (impl_ && impl_->context) impl_->context->make_current();
}

GlBackend Renderer::backend() const {
  return impl_->context->backend();
}
std::string Renderer::gl_renderer() const {
  return impl_->context->renderer();
}
std::string Renderer::gl_version() const {
  return impl_->context->version();
}
int Renderer::effective_samples(int requested) const {
  return impl_->samples_for(requested);
}

RenderResult Renderer::render(int mesh_handle, const RenderOptions& options,
                              const VertexSelection* roi_vertices, const RoiSpec* screen_roi) {
  if (mesh_handle < 0 || std::size_t(mesh_handle) >= impl_->meshes.size()) {
    throw RunError("render: invalid mesh handle " + std::to_string(mesh_handle));
  }
  impl_->context->make_current();
  return impl_->render(*impl_->meshes[std::size_t(mesh_handle)], options, roi_vertices, screen_roi);
}

std::vector<float> Renderer::render_vertex_values(int mesh_handle, const RenderOptions& options,
                                                  std::span<const float> values) {
  if (mesh_handle < 0 || std::size_t(mesh_handle) >= impl_->meshes.size()) {
    throw RunError("render: invalid mesh handle " + std::to_string(mesh_handle));
  }
  impl_->context->make_current();
  return impl_->render_values(*impl_->meshes[std::size_t(mesh_handle)], options, values);
}

RenderResult Renderer::render(const filter::Mesh& mesh, const RenderOptions& options,
                              const VertexSelection* roi_vertices, const RoiSpec* screen_roi) {
  const int handle = upload(mesh);
  RenderResult result = render(handle, options, roi_vertices, screen_roi);
  impl_->meshes.back().reset();  // the one-off mesh is not kept
  return result;
}

}  // namespace persuade::stimulus
