#include "persuade/protocols/saliency_change.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/version.hpp"
#include "persuade/filter/persuasion.hpp"
#include "persuade/filter/roi.hpp"
#include "persuade/filter/saliency.hpp"
#include "persuade/protocols/mesh_source.hpp"
#include "persuade/stimulus/renderer.hpp"

namespace persuade::protocols {
namespace fs = std::filesystem;

namespace {

constexpr double kBackgroundGray = 0.5;

CameraSpec with_planes(const CameraSpec& camera, const filter::Mesh& mesh) {
  CameraSpec c = camera;
  if (c.near_plane && c.far_plane) return c;
  Vec3 centre;
  double radius = 0;
  stimulus::bounding_sphere(mesh.V, centre, radius);
  double near_z = 0, far_z = 0;
  stimulus::choose_clip_planes(c, centre, radius * 1.1, near_z, far_z);
  c.near_plane = near_z;
  c.far_plane = far_z;
  return c;
}

// Blue-white-red for t in [-1, 1].
void diverging(double t, std::uint8_t rgb[3]) {
  t = std::clamp(t, -1.0, 1.0);
  const double a = std::abs(t);
  const double r = t > 0 ? 1.0 : 1.0 - a, g = 1.0 - a, b = t < 0 ? 1.0 : 1.0 - a;
  rgb[0] = static_cast<std::uint8_t>(std::lround(255 * r));
  rgb[1] = static_cast<std::uint8_t>(std::lround(255 * g));
  rgb[2] = static_cast<std::uint8_t>(std::lround(255 * b));
}

// Splats visible vertices' values into the image (the vertex is visible when
// its depth matches the rendered surface's), then fills the covered pixels
// by normalised box averaging of growing radius.
stimulus::Image paint(const filter::Mesh& mesh, const Eigen::VectorXd& change,
                      const CameraSpec& camera, const stimulus::RenderResult& surface,
                      double depth_tolerance, double& max_abs) {
  const int w = surface.coverage.width, h = surface.coverage.height;
  std::vector<double> sum(static_cast<std::size_t>(w) * h, 0.0), weight(sum.size(), 0.0);
  max_abs = 0;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    const auto p = camera.project({mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)});
    if (!p.in_front) continue;
    const int x = static_cast<int>(std::floor(p.u)), y = static_cast<int>(std::floor(p.v));
    if (x < 0 || y < 0 || x >= w || y >= h) continue;
    const std::size_t k = static_cast<std::size_t>(y) * w + x;
    if (!(std::abs(surface.view_depth[k] - p.view_depth) <= depth_tolerance)) continue;
    sum[k] += change[i];
    weight[k] += 1;
    max_abs = std::max(max_abs, std::abs(change[i]));
  }
  stimulus::Image out(w, h, 3);
  const auto gray = static_cast<std::uint8_t>(std::lround(255 * kBackgroundGray));
  std::fill(out.pixels.begin(), out.pixels.end(), gray);
  // Prefix sums for box averages.
  const auto integral = [&](const std::vector<double>& a) {
    std::vector<double> s(static_cast<std::size_t>(w + 1) * (h + 1), 0.0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        s[(y + 1) * (w + 1) + x + 1] = a[static_cast<std::size_t>(y) * w + x] +
                                       s[y * (w + 1) + x + 1] + s[(y + 1) * (w + 1) + x] -
                                       s[y * (w + 1) + x];
    return s;
  };
  const auto S = integral(sum), W = integral(weight);
  const auto box = [&](const std::vector<double>& s, int x, int y, int r) {
    const int x0 = std::max(0, x - r), y0 = std::max(0, y - r);
    const int x1 = std::min(w, x + r + 1), y1 = std::min(h, y + r + 1);
    return s[y1 * (w + 1) + x1] - s[y0 * (w + 1) + x1] - s[y1 * (w + 1) + x0] +
           s[y0 * (w + 1) + x0];
  };
  const double scale = max_abs > 0 ? max_abs : 1.0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (surface.coverage.at(x, y) == 0) continue;
      double value = 0;
      for (int r = 2; r <= 32; r *= 2) {
        const double n = box(W, x, y, r);
        if (n > 0) {
          value = box(S, x, y, r) / n;
          break;
        }
      }
      std::uint8_t rgb[3];
      diverging(value / scale, rgb);
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = rgb[c];
    }
  }
  return out;
}

std::string cache_key(const Protocol& p) {
  std::string text = "program=" + std::string(version()) + "\nprotocol=" + p.sha256 + "\n";
  for (const auto& set : p.image_sets) {
    text += set.name + " " + mesh_identity(p, set.mesh) + " " + set.camera.to_string() + "\n";
  }
  return sha256_hex(text);
}

}  // namespace

std::vector<SaliencyChangeImage> render_saliency_change(const Protocol& p, const fs::path& dir,
                                                        Progress& progress) {
  fs::create_directories(dir);
  const fs::path key_file = dir / "saliency-change.json";
  const std::string key = cache_key(p);
  std::error_code ec;
  std::vector<SaliencyChangeImage> out;
  if (fs::exists(key_file, ec)) {
    try {
      const auto j = nlohmann::json::parse(read_file(key_file));
      if (j.value("key", "") == key) {
        bool intact = true;
        for (const auto& e : j.at("images")) {
          SaliencyChangeImage img;
          img.image_set = e.at("image_set");
          img.region = e.at("region");
          img.png = dir / e.at("file").get<std::string>();
          img.max_abs_change = e.at("max_abs_change");
          img.roi_mean_change = e.at("roi_mean_change");
          img.outside_mean_change = e.at("outside_mean_change");
          intact = intact && fs::exists(img.png, ec);
          out.push_back(img);
        }
        if (intact) return out;
      }
    } catch (const nlohmann::json::exception&) {
      // Rebuild below.
    }
    out.clear();
  }
  std::int64_t total = 0;
  for (const auto& set : p.image_sets) total += static_cast<std::int64_t>(set.regions.size());
  progress.stage("saliency change (Fig. 4)", total);
  stimulus::Renderer renderer(stimulus::GlBackend::egl);
  nlohmann::json images = nlohmann::json::array();
  for (const auto& set : p.image_sets) {
    const filter::Mesh mesh = load_mesh_source(p, set.mesh);
    const CameraSpec camera = with_planes(set.camera, mesh);
    filter::SaliencyParams sp;
    const auto original = filter::mesh_saliency(mesh, sp);
    sp.base_scale = original.base_scale;  // one eps for the mesh and its filtered copy
    stimulus::RenderOptions ro;
    ro.camera = camera;
    ro.keep_depth = true;
    ro.background_gray = kBackgroundGray;
    const auto surface = renderer.render(mesh, ro);
    Vec3 centre;
    double radius = 0;
    stimulus::bounding_sphere(mesh.V, centre, radius);
    for (const auto& region : set.regions) {
      filter::RoiOptions roi;
      roi.camera = camera;
      roi.source_name = "image set '" + set.name + "'";
      filter::PersuasionOptions po;
      po.method = filter::FilterMethod::persuasion;
      po.lambda.lambda_plus = set.lambda_plus;
      po.lambda.lambda_minus = set.lambda_minus;
      po.iterations = set.iterations;
      po.force = true;
      auto result = filter::persuade_mesh(mesh, {region.roi}, roi, po, {region.name});
      filter::Mesh filtered = mesh;
      filtered.V = std::move(result.V);
      const auto after = filter::mesh_saliency(filtered, sp);
      const Eigen::VectorXd change = after.saliency - original.saliency;
      const auto inside = filter::select_roi(mesh, region.roi, roi);
      double in_sum = 0, out_sum = 0;
      std::int64_t in_n = 0, out_n = 0;
      for (Eigen::Index i = 0; i < change.size(); ++i) {
        if (inside.inside[static_cast<std::size_t>(i)]) {
          in_sum += change[i];
          ++in_n;
        } else {
          out_sum += change[i];
          ++out_n;
        }
      }
      SaliencyChangeImage img;
      img.image_set = set.name;
      img.region = region.name;
      img.png = dir / ("fig4-" + set.name + "-" + region.name + ".png");
      img.roi_mean_change = in_n ? in_sum / static_cast<double>(in_n) : 0;
      img.outside_mean_change = out_n ? out_sum / static_cast<double>(out_n) : 0;
      const auto picture = paint(mesh, change, camera, surface, 0.01 * radius, img.max_abs_change);
      stimulus::write_png(img.png, picture);
      images.push_back({{"image_set", img.image_set},
                        {"region", img.region},
                        {"file", img.png.filename().string()},
                        {"max_abs_change", img.max_abs_change},
                        {"roi_mean_change", img.roi_mean_change},
                        {"outside_mean_change", img.outside_mean_change}});
      out.push_back(img);
      progress.advance(static_cast<std::int64_t>(out.size()));
    }
  }
  write_file_atomically(key_file, nlohmann::json{{"key", key}, {"images", images}}.dump(2) + "\n");
  return out;
}

}  // namespace persuade::protocols
