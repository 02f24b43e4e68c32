// The renderer's drawing: GL state, uniforms, the colour pass, the mask and
// value passes.
#include <algorithm>

#include "persuade/core/error.hpp"
#include "renderer_impl.hpp"

namespace persuade::stimulus {
namespace detail {
namespace {

void set_matrix(GLuint program, const char* name, const Mat4& m) {
  float values[16];
  for (int i = 0; i < 16; ++i) values[i] = float(m.m[std::size_t(i)]);
  glUniformMatrix4fv(glGetUniformLocation(program, name), 1, GL_FALSE, values);
}

void set_vec3(GLuint program, const char* name, const Vec3& v) {
  glUniform3f(glGetUniformLocation(program, name), float(v.x), float(v.y), float(v.z));
}

// Back faces are culled only when that cannot change the image: a closed,
// outward mesh (MeshDiagnostics::closed_and_outward) wholly beyond the near
// plane, so every view ray starts outside it. Culling then changes only
// pixels whose centre lies exactly on a contour edge (a fill-rule tie
// between the two faces; a few per image), while it halves the triangles
// llvmpipe rasterises (docs/rendering.md, "Performance").
void set_face_culling(const GpuMesh& g, const CameraSpec& camera, double near_z) {
  const double d = dot(g.center - camera.eye, view_forward(camera));
  if (g.closed_outward && near_z <= d - g.radius) {
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
  } else {
    glDisable(GL_CULL_FACE);
  }
}

}  // namespace
}  // namespace detail

using namespace detail;

void Renderer::Impl::set_common_uniforms(GLuint program, const RenderOptions& o, double near_z,
                                         double far_z) {
  glUseProgram(program);
  set_matrix(program, "view", o.camera.view_matrix());
  set_matrix(program, "projection", o.camera.projection_matrix(near_z, far_z));
  set_vec3(program, "eye_world", o.camera.eye);
  set_vec3(program, "to_eye_ortho", view_forward(o.camera) * -1.0);
  glUniform1i(glGetUniformLocation(program, "orthographic"), o.camera.ortho_height ? 1 : 0);
}

void Renderer::Impl::set_shading_uniforms(const RenderOptions& o) {
  const GLuint p = shade_programs[shade_variant(o)].get();
  Vec3 light = o.light.direction;
  if (!o.light.headlight) {
    const Mat4 view = o.camera.view_matrix();
    light = {view.at(0, 0) * light.x + view.at(0, 1) * light.y + view.at(0, 2) * light.z,
             view.at(1, 0) * light.x + view.at(1, 1) * light.y + view.at(1, 2) * light.z,
             view.at(2, 0) * light.x + view.at(2, 1) * light.y + view.at(2, 2) * light.z};
  }
  set_vec3(p, "light_eye", normalized(light));
  glUniform1f(glGetUniformLocation(p, "ambient"), float(o.ambient));
  glUniform1f(glGetUniformLocation(p, "diffuse"), float(o.diffuse));
  glUniform1f(glGetUniformLocation(p, "albedo"), float(o.albedo_gray));
  glUniform1f(glGetUniformLocation(p, "surface_gray"), float(o.contours.surface_gray));
  glUniform1f(glGetUniformLocation(p, "half_width_px"), float(0.5 * o.contours.line_width_px));
  glUniform1f(glGetUniformLocation(p, "threshold"), float(o.contours.threshold));
  const bool suggestive = o.style == RenderStyle::contours && o.contours.suggestive;
  glUniform1i(glGetUniformLocation(p, "draw_suggestive"), suggestive ? 1 : 0);
  glUniform1i(glGetUniformLocation(p, "draw_occluding"), o.contours.occluding ? 1 : 0);
}

void Renderer::Impl::draw_colour_pass(GpuMesh& g, const RenderOptions& o, int samples,
                                      RenderResult& result) {
  PhaseClock clock(o.time_phases);
  const auto background = float(std::clamp(o.background_gray, 0.0, 1.0));
  const std::uint8_t outside = background_byte(background);
  glBindFramebuffer(GL_FRAMEBUFFER, targets.ms_fbo.get());
  if (samples > 1)
    glEnable(GL_MULTISAMPLE);
  else
    glDisable(GL_MULTISAMPLE);
  glClearColor(background, 0.0f, 0.0f, 0.0f);  // green 0: not covered
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  set_common_uniforms(shade_programs[shade_variant(o)].get(), o, result.near_z, result.far_z);
  set_shading_uniforms(o);
  glDrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
  clock.done(result.phases.draw_ms);
  read_colour_pass(g, o, samples, outside, clock, result);
}

std::vector<float> Renderer::Impl::render_values(GpuMesh& g, const RenderOptions& o,
                                                 std::span<const float> values) {
  if (values.size() != std::size_t(g.mesh.vertex_count())) {
    throw RunError("render: " + std::to_string(values.size()) + " vertex values for " +
                   std::to_string(g.mesh.vertex_count()) + " vertices");
  }
  const int width = o.camera.width, height = o.camera.height;
  ensure_targets(width, height, samples_for(o.msaa_samples));
  double near_z = 0, far_z = 0;
  choose_clip_planes(o.camera, g.center, g.radius, near_z, far_z);
  glBindVertexArray(g.vao.get());
  upload_floats(g.roi.get(), std::vector<float>(values.begin(), values.end()), GL_STREAM_DRAW);
  attribute(2, g.roi.get(), 1);
  glDisableVertexAttribArray(3);
  glVertexAttrib2f(3, 0.0f, 0.0f);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  set_face_culling(g, o.camera, near_z);
  glDisable(GL_BLEND);
  glViewport(0, 0, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, targets.mask_fbo.get());
  glDisable(GL_MULTISAMPLE);
  glClearColor(0, 0, 0, 0);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  set_common_uniforms(value_program.get(), o, near_z, far_z);
  glDrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
  gl::check_error("render vertex values");
  std::vector<float> out = read_vertex_values(targets.mask_fbo.get(), width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glBindVertexArray(0);
  return out;
}

RenderResult Renderer::Impl::render(GpuMesh& g, const RenderOptions& o,
                                    const VertexSelection* roi_vertices,
                                    const RoiSpec* screen_roi) {
  if (roi_vertices != nullptr && roi_vertices->size() != std::size_t(g.mesh.vertex_count())) {
    throw RunError("render: ROI selection has " + std::to_string(roi_vertices->size()) +
                   " entries for " + std::to_string(g.mesh.vertex_count()) + " vertices");
  }
  if (screen_roi != nullptr && !screen_roi->needs_camera()) {
    throw RunError("render: screen_roi must be a circle or rect spec");
  }
  const int width = o.camera.width, height = o.camera.height;
  const int samples = samples_for(o.msaa_samples);
  ensure_targets(width, height, samples);
  RenderResult result;
  choose_clip_planes(o.camera, g.center, g.radius, result.near_z, result.far_z);

  glBindVertexArray(g.vao.get());
  upload_roi(g, roi_vertices);
  if (o.style == RenderStyle::contours) {
    upload_contours(g, o.camera);
  } else {
    glDisableVertexAttribArray(3);
    glVertexAttrib2f(3, 0.0f, 0.0f);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  set_face_culling(g, o.camera, result.near_z);
  glDisable(GL_BLEND);
  glViewport(0, 0, width, height);

  draw_colour_pass(g, o, samples, result);
  if (result.covered_pixels == 0) throw InputError("the camera sees nothing of the mesh");

  // The ROI mask and the depth need a second, single-sample pass (pixel
  // centres, never blended); plain images skip it.
  const bool want_roi = roi_vertices != nullptr || screen_roi != nullptr;
  if (want_roi || o.keep_depth) {
    glBindFramebuffer(GL_FRAMEBUFFER, targets.mask_fbo.get());
    glDisable(GL_MULTISAMPLE);
    glClearColor(0, 0, 0, 0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    set_common_uniforms(mask_program.get(), o, result.near_z, result.far_z);
    glDrawElements(GL_TRIANGLES, g.index_count, GL_UNSIGNED_INT, nullptr);
    gl::check_error("render mask");
    glBindFramebuffer(GL_READ_FRAMEBUFFER, targets.mask_fbo.get());
  }
  if (want_roi) read_roi_mask(width, height, roi_vertices, screen_roi, result);
  if (o.keep_depth) {
    gl::read_view_depth(width, height, result.near_z, result.far_z,
                        o.camera.ortho_height.has_value(), result.view_depth);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glBindVertexArray(0);
  return result;
}

}  // namespace persuade::stimulus
