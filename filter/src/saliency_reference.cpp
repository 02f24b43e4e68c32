// The straightforward saliency baseline: for every vertex and every scale,
// two k-d tree radius searches and std::exp. Kept deliberately simple; it is
// the oracle the fast path is tested against and the benchmark's baseline.
#include <cmath>
#include <vector>

#include <nanoflann.hpp>

#include "persuade/filter/curvature.hpp"
#include "persuade/filter/saliency.hpp"
#include "persuade/filter/topology.hpp"
#include "saliency_common.hpp"

namespace persuade::filter {
namespace {

struct VerticesAdaptor {
  const Vertices& V;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(V.rows()); }
  double kdtree_get_pt(std::size_t i, std::size_t axis) const {
    return V(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(axis));
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, VerticesAdaptor>,
                                        VerticesAdaptor, 3>;

}  // namespace

SaliencyResult mesh_saliency_reference(const Mesh& mesh, const SaliencyParams& params,
                                       std::span<const int> vertices) {
  const detail::GaussianSet gaussians = detail::gaussian_set(mesh.V, params);
  const Eigen::VectorXd curvature = mean_curvature(mesh.V, mesh.F);
  const VerticesAdaptor adaptor{mesh.V};
  Tree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();

  std::vector<int> all;
  if (vertices.empty()) {
    all.resize(static_cast<std::size_t>(mesh.vertex_count()));
    for (std::size_t v = 0; v < all.size(); ++v) all[v] = static_cast<int>(v);
    vertices = all;
  }
  SaliencyResult result;
  detail::describe_scales(gaussians, result);
  const auto n = static_cast<Eigen::Index>(vertices.size());
  result.per_scale.assign(gaussians.fine.size(), Eigen::VectorXd::Zero(n));
  const auto gaussian_mean = [&](const double* q, int g,
                                 std::vector<std::pair<unsigned, double>>& found) {
    const auto gi = static_cast<std::size_t>(g);
    tree.radiusSearch(q, gaussians.support_squared[gi], found,
                      nanoflann::SearchParams(32, 0, false));
    double sum_w = 0, sum_wc = 0;
    for (const auto& [p, d2] : found) {
      const double w = std::exp(-d2 * gaussians.exponent_scale[gi]);
      sum_w += w;
      sum_wc += w * curvature[static_cast<Eigen::Index>(p)];
    }
    return sum_wc / sum_w;
  };
#pragma omp parallel
  {
    std::vector<std::pair<unsigned, double>> found;
#pragma omp for schedule(dynamic, 16)
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Index v = vertices[static_cast<std::size_t>(k)];
      const double q[3] = {mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2)};
      for (std::size_t i = 0; i < gaussians.fine.size(); ++i) {
        result.per_scale[i][k] = std::abs(gaussian_mean(q, gaussians.fine[i], found) -
                                          gaussian_mean(q, gaussians.coarse[i], found));
      }
    }
  }
  const VertexAdjacency adjacency = vertex_adjacency(mesh.F, mesh.vertex_count());
  if (all.empty()) {
    normalise_saliency(detail::restrict_adjacency(adjacency, vertices, mesh.vertex_count()),
                       params.local_maximum_floor, result);
  } else {
    normalise_saliency(adjacency, params.local_maximum_floor, result);
  }
  return result;
}

}  // namespace persuade::filter
