#include "saliency_common.hpp"

#include <algorithm>
#include <cmath>

#include "persuade/core/error.hpp"
#include "persuade/filter/mesh_check.hpp"

namespace persuade::filter {
namespace detail {

GaussianSet gaussian_set(const Vertices& V, const SaliencyParams& params) {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (params.base_scale != 0 && !positive(params.base_scale))
    throw InputError("saliency base scale must be positive, got " +
                     std::to_string(params.base_scale));
  if (params.base_scale == 0 && !positive(params.base_scale_fraction))
    throw InputError("saliency base scale fraction must be positive, got " +
                     std::to_string(params.base_scale_fraction));
  if (params.scale_multiples.empty()) throw InputError("saliency needs at least one scale");
  for (const double k : params.scale_multiples)
    if (!positive(k)) throw InputError("saliency scale multiples must be positive");
  if (!(params.local_maximum_floor >= 0 && params.local_maximum_floor < 1))
    throw InputError("saliency local maximum floor must be in [0, 1)");

  GaussianSet set;
  set.base_scale = params.base_scale > 0 ? params.base_scale
                                         : params.base_scale_fraction * bounding_box_diagonal(V);
  if (!positive(set.base_scale)) throw InputError("the mesh has a zero-size bounding box");
  std::vector<double> multiples;
  for (const double k : params.scale_multiples) {
    multiples.push_back(k);
    multiples.push_back(2 * k);
  }
  std::sort(multiples.begin(), multiples.end());
  multiples.erase(std::unique(multiples.begin(), multiples.end()), multiples.end());
  for (const double k : multiples) {
    const double sigma = k * set.base_scale;
    set.sigma.push_back(sigma);
    set.support_squared.push_back((2 * sigma) * (2 * sigma));
    set.exponent_scale.push_back(1.0 / (2 * sigma * sigma));
  }
  const auto index_of = [&](double k) {
    return static_cast<int>(std::lower_bound(multiples.begin(), multiples.end(), k) -
                            multiples.begin());
  };
  for (const double k : params.scale_multiples) {
    set.fine.push_back(index_of(k));
    set.coarse.push_back(index_of(2 * k));
  }
  return set;
}

VertexAdjacency restrict_adjacency(const VertexAdjacency& adjacency, std::span<const int> vertices,
                                   Eigen::Index vertex_count) {
  std::vector<int> slot(static_cast<std::size_t>(vertex_count), -1);
  for (std::size_t i = 0; i < vertices.size(); ++i)
    slot[static_cast<std::size_t>(vertices[i])] = static_cast<int>(i);
  VertexAdjacency restricted;
  restricted.offsets.push_back(0);
  for (const int v : vertices) {
    for (const int u : adjacency.neighbors(v))
      if (slot[static_cast<std::size_t>(u)] >= 0)
        restricted.indices.push_back(slot[static_cast<std::size_t>(u)]);
    restricted.offsets.push_back(static_cast<std::int64_t>(restricted.indices.size()));
  }
  return restricted;
}

void describe_scales(const GaussianSet& gaussians, SaliencyResult& result) {
  result.base_scale = gaussians.base_scale;
  result.sigmas.clear();
  for (const int g : gaussians.fine)
    result.sigmas.push_back(gaussians.sigma[static_cast<std::size_t>(g)]);
}

}  // namespace detail

void normalise_saliency(const VertexAdjacency& adjacency, double local_maximum_floor,
                        SaliencyResult& result) {
  const Eigen::Index n = result.per_scale.empty() ? 0 : result.per_scale.front().size();
  result.saliency = Eigen::VectorXd::Zero(n);
  result.scale_weights.clear();
  for (const Eigen::VectorXd& map : result.per_scale) {
    Eigen::Index global = 0;
    const double maximum = n > 0 ? map.maxCoeff(&global) : 0.0;
    if (!(maximum > 0)) {
      result.scale_weights.push_back(0.0);
      continue;
    }
    double sum = 0;
    std::int64_t count = 0;
    for (Eigen::Index v = 0; v < n; ++v) {
      if (v == global || map[v] < local_maximum_floor * maximum) continue;
      bool is_maximum = true;
      for (const int u : adjacency.neighbors(v)) {
        if (!(map[v] > map[u])) {
          is_maximum = false;
          break;
        }
      }
      if (is_maximum) {
        sum += map[v] / maximum;
        ++count;
      }
    }
    const double mean_of_maxima = count > 0 ? sum / static_cast<double>(count) : 0.0;
    const double weight = (1.0 - mean_of_maxima) * (1.0 - mean_of_maxima) / maximum;
    result.scale_weights.push_back(weight);
    result.saliency += weight * map;
  }
}

}  // namespace persuade::filter
