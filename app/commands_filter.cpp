// persuade filter: the persuasion and Gaussian mesh filters (paper §5).
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "persuade/core/camera.hpp"
#include "persuade/core/error.hpp"
#include "persuade/core/roi_spec.hpp"
#include "persuade/filter/mesh_io.hpp"
#include "persuade/filter/persuasion.hpp"
#include "persuade/filter/saliency.hpp"
#include "persuade/protocols/region_file.hpp"

namespace persuade::app {
namespace {

struct FilterArgs {
  std::string input, output;
  std::vector<std::string> rois;
  std::string camera;
  std::string method = "persuasion";
  std::string map = "approx";
  std::string gaussian_area = "absolute";
  double lambda_plus = 0.2, lambda_minus = 0.2;
  int iterations = 5;
  double sigma_c = 0, sigma_f = 0;
  bool force = false, prevent_degenerate = false, json = false;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Mean Lee saliency over the region's vertices (dist < r), computed only on
// the region and its band (subset API). Both meshes use the input's eps and
// the input's normalisation weights, so "after" measures the change of the
// raw centre-surround maps; `after_renormalised` normalises the filtered
// mesh by its own maxima instead.
struct SaliencyReport {
  double before = 0, after = 0, after_renormalised = 0, seconds = 0;
};

SaliencyReport roi_saliency(const filter::Mesh& mesh, const filter::Vertices& filtered,
                            const filter::DistanceField& field) {
  std::vector<int> subset, inside;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    if (!std::isfinite(field.dist[v])) continue;
    if (field.dist[v] < field.radius[v]) inside.push_back(static_cast<int>(subset.size()));
    subset.push_back(static_cast<int>(v));
  }
  const auto start = std::chrono::steady_clock::now();
  filter::SaliencySolver solver(mesh);
  const filter::SaliencyResult before = solver.compute_subset(subset);
  solver.set_positions(filtered);
  const filter::SaliencyResult after = solver.compute_subset(subset);
  const auto mean_inside = [&](const Eigen::VectorXd& values) {
    double sum = 0;
    for (int k : inside) sum += values[k];
    return sum / static_cast<double>(inside.size());
  };
  Eigen::VectorXd after_fixed = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(subset.size()));
  for (std::size_t i = 0; i < after.per_scale.size(); ++i) {
    after_fixed += before.scale_weights[i] * after.per_scale[i];
  }
  SaliencyReport report;
  report.before = mean_inside(before.saliency);
  report.after = mean_inside(after_fixed);
  report.after_renormalised = mean_inside(after.saliency);
  report.seconds = seconds_since(start);
  return report;
}

void run_filter(const FilterArgs& a) {
  std::vector<RoiSpec> regions;
  std::optional<CameraSpec> region_camera;  // from an @REGION.toml argument
  for (const auto& text : a.rois) {
    regions.push_back(protocols::parse_roi_argument(text, {}, &region_camera));
  }
  filter::RoiOptions roi;
  if (!a.camera.empty()) {
    roi.camera = CameraSpec::parse(a.camera);
  } else if (region_camera) {
    roi.camera = region_camera;
  }
  roi.source_name = a.input;
  filter::PersuasionOptions options;
  options.method = filter::parse_filter_method(a.method);
  options.map = filter::parse_curvature_map_kind(a.map);
  options.gaussian_area = filter::parse_gaussian_area_rule(a.gaussian_area, "--gaussian-area");
  options.lambda = {a.lambda_plus, a.lambda_minus};
  options.iterations = a.iterations;
  options.bilateral = {a.sigma_c, a.sigma_f};
  options.force = a.force;
  options.prevent_degenerate = a.prevent_degenerate;
  filter::validate_persuasion_options(options);
  filter::mesh_format_from_path(a.output);  // fail on a bad extension before the work

  filter::Mesh mesh = filter::read_mesh(a.input);
  const auto start = std::chrono::steady_clock::now();
  const filter::PersuadeMeshResult result =
      filter::persuade_mesh(mesh, regions, roi, options, a.rois);
  const double seconds = seconds_since(start);
  const SaliencyReport saliency = roi_saliency(mesh, result.V, result.field);

  filter::Mesh out = mesh;
  out.V = result.V;
  out.vertex_attributes["delta_c"] = result.delta_c;
  // dist beyond the band is +inf; written as −1 ("not reached").
  out.vertex_attributes["dist"] =
      result.field.dist.unaryExpr([](double d) { return std::isfinite(d) ? d : -1.0; });
  filter::write_mesh(a.output, out);

  const std::int64_t degenerate =
      result.iterations.empty() ? 0 : result.iterations.back().degenerate_triangles;
  const double change_pct = 100.0 * (saliency.after - saliency.before) / saliency.before;
  if (a.json) {
    nlohmann::json per_iteration = nlohmann::json::array();
    for (const auto& it : result.iterations) {
      per_iteration.push_back({{"degenerate_triangles", it.degenerate_triangles},
                               {"damped_vertices", it.damped_vertices},
                               {"max_step", it.max_step}});
    }
    print_json({{"vertices", mesh.V.rows()},
                {"vertices_involved", static_cast<std::int64_t>(result.involved.size())},
                {"iterations", options.iterations},
                {"seconds", seconds},
                {"saliency_seconds", saliency.seconds},
                {"roi_saliency_before", saliency.before},
                {"roi_saliency_after", saliency.after},
                {"roi_saliency_change_pct", change_pct},
                {"degenerate_triangles", degenerate},
                {"roi_saliency_after_renormalised", saliency.after_renormalised},
                {"region_radius", result.field.region_radius},
                {"sigma_c", result.sigma_c},
                {"gaussian_sigma", result.gaussian_sigma},
                {"per_iteration", per_iteration}});
    return;
  }
  std::cout << "filtered " << result.involved.size() << " of " << mesh.V.rows() << " vertices in "
            << options.iterations << " iterations (" << seconds << " s)\n"
            << "ROI saliency " << saliency.before << " -> " << saliency.after << " ("
            << (change_pct >= 0 ? "+" : "") << change_pct << " %)\n"
            << "degenerate triangles: " << degenerate << "\n"
            << "wrote " << a.output << "\n";
}

}  // namespace

void register_filter_commands(CLI::App& root) {
  auto args = std::make_shared<FilterArgs>();
  auto* cmd = root.add_subcommand(
      "filter", "Apply the persuasion filter (or the Gaussian baseline) to regions of a mesh");
  cmd->add_option("input", args->input, "Input mesh (.ply .obj .off .stl)")->required();
  cmd->add_option("-o,--output", args->output, "Output mesh; PLY keeps delta_c and dist")
      ->required();
  cmd->add_option("--roi", args->rois,
                  "Region: sphere:x,y,z,r | circle:u,v,r | rect:u0,v0,u1,v1 | vertices:FILE | "
                  "@REGION.toml from persuade select (repeatable; nearest region wins)")
      ->required();
  cmd->add_option("--camera", args->camera,
                  "eye=x,y,z;target=x,y,z;up=x,y,z;fov=deg;size=WxH (for circle/rect)");
  cmd->add_option("--method", args->method, "persuasion | gaussian")->capture_default_str();
  cmd->add_option("--map", args->map, "Curvature change map: approx | computed")
      ->capture_default_str();
  cmd->add_option("--lambda-plus", args->lambda_plus, "λ+, peak sharpening")->capture_default_str();
  cmd->add_option("--lambda-minus", args->lambda_minus, "λ−, depth of the smoothing ring")
      ->capture_default_str();
  cmd->add_option("--iterations", args->iterations, "Filter iterations")->capture_default_str();
  cmd->add_option("--sigma-c", args->sigma_c,
                  "Bilateral closeness σ_c, mesh units (default 0.3 % of the bbox diagonal)");
  cmd->add_option("--sigma-f", args->sigma_f,
                  "Bilateral feature σ_f, mesh units (default per-vertex std-dev of offsets)");
  cmd->add_option("--gaussian-area", args->gaussian_area,
                  "Gaussian σ rule: absolute (∫G = ∫|ΔC|) | positive (∫G = ∫max(ΔC,0))")
      ->capture_default_str();
  cmd->add_flag("--force", args->force, "Allow λ outside 0.1 ≤ λ− ≤ λ+ ≤ 0.3");
  cmd->add_flag("--prevent-degenerate", args->prevent_degenerate,
                "Damp the steps of vertices whose triangles would degenerate");
  cmd->add_flag("--json", args->json, "Print one JSON object with the figures");
  cmd->callback([args] { run_filter(*args); });
}

}  // namespace persuade::app
