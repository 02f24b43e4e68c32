#include "persuade/stimulus/image_set.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"
#include "persuade/filter/mesh_io.hpp"

namespace persuade::stimulus {
namespace {

[[noreturn]] void rethrow_for(const std::filesystem::path& mesh, const InputError& e) {
  throw InputError(SourceLocation{mesh.string(), {}, {}}, e.message());
}

}  // namespace

RoiArgument RoiArgument::parse(std::string_view text) {
  RoiArgument roi;
  roi.text = std::string(text);
  if (text.rfind("attribute:", 0) != 0) {
    roi.spec = RoiSpec::parse(text);
    return roi;
  }
  const auto body = text.substr(10);
  const auto op = body.find_first_of("<>");
  const std::string forms = "expected attribute:NAME<VALUE or attribute:NAME>VALUE";
  if (op == std::string_view::npos || op == 0) {
    throw InputError("ROI spec '" + roi.text + "': " + forms);
  }
  roi.attribute = std::string(text::trim(body.substr(0, op)));
  roi.less = body[op] == '<';
  const auto value = text::parse_double(text::trim(body.substr(op + 1)));
  if (!value || !std::isfinite(*value)) {
    throw InputError("ROI spec '" + roi.text + "': threshold is not a number (" + forms + ")");
  }
  roi.threshold = *value;
  return roi;
}

CameraSpec default_camera(const Vec3& center, double radius, int width, int height) {
  CameraSpec camera;
  camera.width = width;
  camera.height = height;
  camera.fov_deg = 30.0;
  const double half_fov = 0.5 * camera.fov_deg * std::numbers::pi / 180.0;
  // The smaller image dimension sees tan(half_fov_min); fill 90 % of it.
  const double tan_min = std::tan(half_fov) * std::min(1.0, camera.aspect());
  const double r = radius > 0 ? radius : 1.0;
  const double distance = r / (0.9 * tan_min) * std::sqrt(1.0 + 0.81 * tan_min * tan_min);
  camera.target = center;
  camera.eye = center + Vec3{0, 0, distance};
  camera.up = {0, 1, 0};
  return camera;
}

ImageSetResult render_image_set(const ImageSetJob& job, GlBackend backend, Renderer* renderer) {
  if (job.inputs.empty()) throw InputError("render: no input mesh");
  if (job.outputs.size() != job.inputs.size()) {
    throw InputError("render: " + std::to_string(job.inputs.size()) + " input mesh(es) but " +
                     std::to_string(job.outputs.size()) +
                     " output image(s); give one -o per input");
  }
  if (job.roi && job.masks.size() != job.inputs.size()) {
    throw InputError("render: --roi needs one --roi-mask per input (" +
                     std::to_string(job.inputs.size()) + " input(s), " +
                     std::to_string(job.masks.size()) + " mask(s))");
  }
  if (!job.roi && !job.masks.empty()) throw InputError("render: --roi-mask needs --roi");

  std::vector<filter::Mesh> meshes;
  meshes.reserve(job.inputs.size());
  for (const auto& path : job.inputs) meshes.push_back(filter::read_mesh(path));

  // One bounding sphere for the whole set: same default camera, same planes.
  Eigen::RowVector3d lo = meshes.front().V.colwise().minCoeff(),
                     hi = meshes.front().V.colwise().maxCoeff();
  for (const auto& m : meshes) {
    lo = lo.cwiseMin(m.V.colwise().minCoeff());
    hi = hi.cwiseMax(m.V.colwise().maxCoeff());
  }
  const Vec3 center{0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  const double radius = 0.5 * (hi - lo).norm();

  ImageSetResult result;
  result.camera = job.camera ? *job.camera : default_camera(center, radius, job.width, job.height);
  if (job.size_given) {
    result.camera.width = job.width;
    result.camera.height = job.height;
  }
  double near_z = 0, far_z = 0;
  try {
    choose_clip_planes(result.camera, center, radius, near_z, far_z);
  } catch (const InputError& e) {
    rethrow_for(job.inputs.front(), e);
  }
  result.camera.near_plane = near_z;
  result.camera.far_plane = far_z;

  std::unique_ptr<Renderer> own;
  if (renderer == nullptr) {
    own = std::make_unique<Renderer>(backend);
    renderer = own.get();
  }
  result.gl_renderer = renderer->gl_renderer();
  result.msaa_samples = renderer->effective_samples(job.options.msaa_samples);

  RenderOptions options = job.options;
  options.camera = result.camera;
  std::vector<RenderResult> images;
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const auto& mesh = meshes[i];
    ImageSetEntry entry;
    entry.input = job.inputs[i];
    entry.output = job.outputs[i];
    entry.vertices = mesh.vertex_count();
    entry.faces = mesh.face_count();
    const auto start = std::chrono::steady_clock::now();
    try {
      VertexSelection selection;
      const RoiSpec* screen = nullptr;
      const VertexSelection* vertices = nullptr;
      if (job.roi) {
        entry.mask = job.masks[i];
        if (!job.roi->spec) {
          selection = select_vertices_by_attribute(mesh, job.roi->attribute, job.roi->threshold,
                                                   job.roi->less);
          vertices = &selection;
        } else if (job.roi->spec->needs_camera()) {
          screen = &*job.roi->spec;
        } else {
          selection = select_vertices(mesh, *job.roi->spec);
          vertices = &selection;
        }
      }
      images.push_back(renderer->render(mesh, options, vertices, screen));
    } catch (const InputError& e) {
      if (!e.location().file.empty()) throw;
      rethrow_for(entry.input, e);
    }
    entry.render_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    entry.covered_pixels = images.back().covered_pixels;
    entry.roi_pixels = images.back().roi_pixels;
    if (job.roi && entry.roi_pixels == 0) {
      throw InputError(SourceLocation{entry.input.string(), {}, {}},
                       "ROI '" + job.roi->text + "' is not visible from the camera (empty mask)");
    }
    result.entries.push_back(entry);
  }
  // Everything rendered: only now write, so a bad input leaves no files.
  for (std::size_t i = 0; i < images.size(); ++i) {
    write_png(job.outputs[i], images[i].color);
    if (job.roi) write_png(job.masks[i], images[i].roi_mask);
  }
  return result;
}

}  // namespace persuade::stimulus
