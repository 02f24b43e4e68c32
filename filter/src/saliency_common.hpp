#pragma once
// Pieces shared by the fast and the reference saliency implementations, so
// that both classify neighbourhood membership with bit-identical numbers.
#include <span>
#include <vector>

#include "persuade/filter/mesh.hpp"
#include "persuade/filter/saliency.hpp"
#include "persuade/filter/topology.hpp"

namespace persuade::filter::detail {

/// The distinct Gaussians of all scales (s_i and 2 s_i), ascending.
struct GaussianSet {
  std::vector<double> sigma;
  std::vector<double> support_squared;  // (2 sigma)^2: N(v, 2 sigma) is d2 < this
  std::vector<double> exponent_scale;   // 1 / (2 sigma^2): w = exp(-d2 * this)
  std::vector<int> fine;                // scale i -> index of s_i
  std::vector<int> coarse;              // scale i -> index of 2 s_i
  double base_scale = 0;
};

/// Validates `params` (InputError) and derives the Gaussians for `V`.
GaussianSet gaussian_set(const Vertices& V, const SaliencyParams& params);

/// The 1-rings of `vertices` restricted to the subset, in subset indices.
VertexAdjacency restrict_adjacency(const VertexAdjacency& adjacency, std::span<const int> vertices,
                                   Eigen::Index vertex_count);

/// Fills result.sigmas / base_scale from the set.
void describe_scales(const GaussianSet& gaussians, SaliencyResult& result);

}  // namespace persuade::filter::detail
