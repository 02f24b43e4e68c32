// The renderer's GL resources: render targets, sample counts, mesh buffers
// and the per-render ROI and contour attributes.
#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "persuade/core/error.hpp"
#include "persuade/filter/mesh_check.hpp"
#include "renderer_impl.hpp"

namespace persuade::stimulus {
namespace detail {
namespace {

std::vector<float> smooth_normals(const filter::Mesh& mesh) {
  std::vector<double> n(std::size_t(mesh.vertex_count()) * 3, 0.0);
  for (Eigen::Index f = 0; f < mesh.face_count(); ++f) {
    const Eigen::RowVector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                             c = mesh.V.row(mesh.F(f, 2));
    const Eigen::RowVector3d area_normal = (b - a).cross(c - a);  // |.| = 2 area
    for (int k = 0; k < 3; ++k) {
      const auto i = std::size_t(mesh.F(f, k)) * 3;
      for (int d = 0; d < 3; ++d) n[i + std::size_t(d)] += area_normal[d];
    }
  }
  std::vector<float> out(n.size());
  for (std::size_t i = 0; i < n.size(); i += 3) {
    const double length = std::sqrt(n[i] * n[i] + n[i + 1] * n[i + 1] + n[i + 2] * n[i + 2]);
    const double s = length > 0 ? 1.0 / length : 0.0;
    for (std::size_t d = 0; d < 3; ++d) out[i + d] = float(n[i + d] * s);
  }
  return out;
}

}  // namespace

void upload_floats(GLuint buffer, const std::vector<float>& data, GLenum usage) {
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(float)), data.data(), usage);
}

void attribute(GLuint location, GLuint buffer, GLint components) {
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glEnableVertexAttribArray(location);
  glVertexAttribPointer(location, components, GL_FLOAT, GL_FALSE, 0, nullptr);
}

std::vector<int> supported_sample_counts() {
  GLint count = 0;
  glGetInternalformativ(GL_RENDERBUFFER, GL_RG8, GL_NUM_SAMPLE_COUNTS, 1, &count);
  std::vector<int> counts(std::size_t(std::max(count, 0)), 0);
  if (count > 0) glGetInternalformativ(GL_RENDERBUFFER, GL_RG8, GL_SAMPLES, count, counts.data());
  if (glGetError() != GL_NO_ERROR || count <= 0) {
    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    counts.clear();
    for (int n = 2; n <= max_samples; n *= 2) counts.push_back(n);
  }
  std::sort(counts.begin(), counts.end());
  return counts;
}

}  // namespace detail

using namespace detail;

int Renderer::Impl::samples_for(int requested) const {
  if (requested <= 1 || sample_counts.empty()) return 1;
  const auto at_least = std::lower_bound(sample_counts.begin(), sample_counts.end(), requested);
  return at_least != sample_counts.end() ? *at_least : sample_counts.back();
}

void Renderer::Impl::ensure_targets(int width, int height, int samples) {
  if (targets.width == width && targets.height == height && targets.samples == samples) return;
  targets = Targets{};
  targets.width = width;
  targets.height = height;
  targets.samples = samples;
  gl::make_renderbuffer(targets.ms_color, GL_RG8, width, height, samples);
  gl::make_renderbuffer(targets.ms_depth, GL_DEPTH_COMPONENT32F, width, height, samples);
  gl::make_framebuffer(targets.ms_fbo, targets.ms_color.get(), targets.ms_depth.get(), width,
                       height);
  gl::make_renderbuffer(targets.resolve_color, GL_RG8, width, height, 1);
  gl::make_framebuffer(targets.resolve_fbo, targets.resolve_color.get(), 0, width, height);
  gl::make_renderbuffer(targets.mask_color, GL_RGBA8, width, height, 1);
  gl::make_renderbuffer(targets.mask_depth, GL_DEPTH_COMPONENT32F, width, height, 1);
  gl::make_framebuffer(targets.mask_fbo, targets.mask_color.get(), targets.mask_depth.get(), width,
                       height);
  gl::check_error("framebuffer setup");
}

void Renderer::Impl::upload_contours(GpuMesh& g, const CameraSpec& camera) {
  if (g.curvature.empty() && g.mesh.vertex_count() > 0) {
    g.curvature = compute_curvature_tensors(g.mesh);
  }
  const auto n = std::size_t(g.mesh.vertex_count());
  std::vector<float> data(2 * n);
  const Vec3 ortho_to_eye = view_forward(camera) * -1.0;
  const double scale = g.diagonal * g.diagonal;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p{g.mesh.V(Eigen::Index(i), 0), g.mesh.V(Eigen::Index(i), 1),
                 g.mesh.V(Eigen::Index(i), 2)};
    const Vec3 to_eye = camera.ortho_height ? ortho_to_eye : normalized(camera.eye - p);
    const RadialCurvature rc = radial_curvature(g.curvature[i], to_eye);
    data[2 * i] = float(rc.kappa_r * g.diagonal);
    data[2 * i + 1] = float(rc.dw_kappa_r * rc.sin_theta * scale);
  }
  glBindVertexArray(g.vao.get());
  upload_floats(g.contour.get(), data, GL_STREAM_DRAW);
  attribute(3, g.contour.get(), 2);
}

void Renderer::Impl::upload_roi(GpuMesh& g, const VertexSelection* roi) {
  glBindVertexArray(g.vao.get());
  if (roi == nullptr) {
    glDisableVertexAttribArray(2);
    glVertexAttrib1f(2, 0.0f);
    return;
  }
  std::vector<float> data(roi->size());
  for (std::size_t i = 0; i < roi->size(); ++i) data[i] = (*roi)[i] != 0 ? 1.0f : 0.0f;
  upload_floats(g.roi.get(), data, GL_STREAM_DRAW);
  attribute(2, g.roi.get(), 1);
}

int Renderer::upload(const filter::Mesh& mesh) {
  impl_->context->make_current();
  auto g = std::make_unique<GpuMesh>();
  g->mesh = mesh;
  bounding_sphere(mesh.V, g->center, g->radius);
  if (mesh.vertex_count() > 0) {
    const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
    g->box_lo = {lo[0], lo[1], lo[2]};
    g->box_hi = {hi[0], hi[1], hi[2]};
  }
  g->diagonal = 2.0 * g->radius;
  g->vao.reset(gl::gen_vertex_array());
  g->positions.reset(gl::gen_buffer());
  g->normals.reset(gl::gen_buffer());
  g->indices.reset(gl::gen_buffer());
  g->roi.reset(gl::gen_buffer());
  g->contour.reset(gl::gen_buffer());
  glBindVertexArray(g->vao.get());
  std::vector<float> positions(std::size_t(mesh.vertex_count()) * 3);
  for (Eigen::Index i = 0; i < mesh.vertex_count(); ++i) {
    for (int d = 0; d < 3; ++d)
      positions[std::size_t(i) * 3 + std::size_t(d)] = float(mesh.V(i, d));
  }
  upload_floats(g->positions.get(), positions, GL_STATIC_DRAW);
  attribute(0, g->positions.get(), 3);
  upload_floats(g->normals.get(), smooth_normals(mesh), GL_STATIC_DRAW);
  attribute(1, g->normals.get(), 3);
  std::vector<GLuint> indices(std::size_t(mesh.face_count()) * 3);
  for (Eigen::Index f = 0; f < mesh.face_count(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      if (v < 0 || v >= mesh.vertex_count()) {
        throw InputError("face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                         " of " + std::to_string(mesh.vertex_count()));
      }
      indices[std::size_t(f) * 3 + std::size_t(k)] = GLuint(v);
    }
  }
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g->indices.get());
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(indices.size() * sizeof(GLuint)), indices.data(),
               GL_STATIC_DRAW);
  g->index_count = GLsizei(indices.size());
  g->closed_outward = filter::diagnose_mesh(mesh).closed_and_outward();  // indices checked above
  glDisableVertexAttribArray(2);
  glDisableVertexAttribArray(3);
  glBindVertexArray(0);
  gl::check_error("mesh upload");
  impl_->meshes.push_back(std::move(g));
  return int(impl_->meshes.size()) - 1;
}

}  // namespace persuade::stimulus
