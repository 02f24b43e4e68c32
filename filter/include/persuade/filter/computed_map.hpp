#pragma once
// The curvature change map COMPUTED from a desired saliency change (paper
// §5.2, the green curve of Fig. 3a), on the mesh's own vertices.
//
// Desired saliency change: ΔS(v) = 1 inside the regions (dist(v) < r), 0
// outside. Centre-surround operator at scale σ:
//   (C_σ x)(v) = w1 G(x, v, σ) − w2 G(x, v, 2σ),
// G(x, v, s) the Gaussian-weighted average exp(−|v − p|²/2s²) of x over
// N(v, 2s) (Lee et al.'s averaging). For every scale σ_i we solve
// C_σi ΔC_i = ΔS and sum ΔC = Σ_i ΔC_i.
//
// The operator is a low-pass filter (its symbol 3/4 e^{−k²σ²/2} −
// 1/4 e^{−2k²σ²} lies in (0, 1/2]), so the exact inverse of a step is
// unbounded at high frequencies; we solve by `iterations` Richardson steps
// x ← x + (ΔS − C x) from x = 0, a truncated Neumann series that inverts
// the low frequencies (x → 2 where ΔS is flat) and regularises the rest.
// Scales are tied to r (σ_i = s_i · r, r the largest region radius) so the
// negative lobe reaches ~3r as in Fig. 3a; with Lee's ε-scales it would be a
// thin ring at the boundary. Unknowns: the vertices of the band (finite
// dist); ΔC = 0 elsewhere.
//
// Thread safety: pure function; runs on all OpenMP threads.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "persuade/filter/distance_field.hpp"
#include "persuade/filter/mesh.hpp"

namespace persuade::filter {

struct ComputedMapOptions {
  std::vector<double> scales_over_r = {0.125, 0.25, 0.5};
  double w1 = 0.75;
  double w2 = 0.25;
  int iterations = 30;
  /// Refuse (InputError) when the operators would hold more weights than this.
  std::int64_t max_weights = 40'000'000;
};

/// Raw multiscale ΔC per vertex (#V; 0 where not solved for). Needs a field
/// computed with band_radii ≥ 3 (vertices beyond it are treated as far away).
Eigen::VectorXd computed_curvature_change(const Mesh& mesh, const DistanceField& field,
                                          const ComputedMapOptions& options = {});

}  // namespace persuade::filter
