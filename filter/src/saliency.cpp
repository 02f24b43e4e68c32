// The fast saliency path: see saliency.hpp for the method and why it agrees
// with the reference implementation.
#include "persuade/filter/saliency.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "persuade/filter/curvature.hpp"
#include "persuade/filter/neighbors.hpp"
#include "persuade/filter/topology.hpp"
#include "saliency_common.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace persuade::filter {
namespace {

using detail::GaussianSet;

/// exp(x) for x in (-2, 0]: exp(x/8) by its degree-9 Taylor polynomial
/// (truncation error below 3e-13 on [-1/4, 0]), squared three times.
/// Branch-free arithmetic only, so loops over it vectorise.
inline double exp_on_gaussian_support(double x) {
  const double y = 0.125 * x;
  double p = 1.0 / 362880.0;
  p = p * y + 1.0 / 40320.0;
  p = p * y + 1.0 / 5040.0;
  p = p * y + 1.0 / 720.0;
  p = p * y + 1.0 / 120.0;
  p = p * y + 1.0 / 24.0;
  p = p * y + 1.0 / 6.0;
  p = p * y + 0.5;
  p = p * y + 1.0;
  p = p * y + 1.0;
  p *= p;
  p *= p;
  return p * p;
}

/// Gaussian-weighted mean of c over the first n points.
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
double
weighted_mean(const double* __restrict d2, const double* __restrict c, std::size_t n,
              double exponent_scale) {
  double sum_w = 0, sum_wc = 0;
#pragma omp simd reduction(+ : sum_w, sum_wc)
  for (std::size_t j = 0; j < n; ++j) {
    const double w = exp_on_gaussian_support(-d2[j] * exponent_scale);
    sum_w += w;
    sum_wc += w * c[j];
  }
  return sum_wc / sum_w;
}

/// Squared distances from q to the points at sorted positions [begin, end)
/// (coordinates in separate arrays), formed exactly as the reference
/// (nanoflann) forms them, so membership of N(v, 2 sigma) agrees bit for bit.
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
void squared_distances(const double* __restrict x, const double* __restrict y,
                       const double* __restrict z, std::size_t n, const double* q,
                       double* __restrict d2_out) {
  const double qx = q[0], qy = q[1], qz = q[2];
#pragma omp simd
  for (std::size_t j = 0; j < n; ++j) {
    const double dx = x[j] - qx;
    const double dy = y[j] - qy;
    const double dz = z[j] - qz;
    d2_out[j] = dx * dx + dy * dy + dz * dz;
  }
}

/// bin[j] = the number of thresholds[0..count) that d2[j] is not below.
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
void count_bins(const double* __restrict d2, std::size_t n, const double* thresholds,
                std::size_t count, double* __restrict bin) {
  for (std::size_t j = 0; j < n; ++j) bin[j] = 0.0;
  for (std::size_t k = 0; k < count; ++k) {
    const double t = thresholds[k];
#pragma omp simd
    for (std::size_t j = 0; j < n; ++j) bin[j] += d2[j] < t ? 0.0 : 1.0;
  }
}

/// Per-thread buffers for one vertex's neighbourhood.
struct Scratch {
  std::vector<double> d2, c, sorted_d2, sorted_c;
  std::vector<double> bin;  // small integers, double so the passes vectorise
  std::vector<std::size_t> bin_start;
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges;
  std::vector<double> means;
};

/// The raw maps S_i at vertex v, written to maps[i][out].
struct SortedPoints {
  std::vector<double> x, y, z, curvature;  // in the grid's sorted order
};

void saliency_at(const PointGrid& grid, const SortedPoints& points, const GaussianSet& g,
                 const double q[3], Scratch& s, std::vector<Eigen::VectorXd>& maps,
                 Eigen::Index out) {
  const std::size_t gaussians = g.sigma.size();
  const double* support = g.support_squared.data();
  // 1. The candidate ranges of the largest support.
  s.ranges.clear();
  std::size_t candidates = 0;
  grid.for_each_candidate_range(q, std::sqrt(support[gaussians - 1]),
                                [&](std::int64_t begin, std::int64_t end) {
                                  s.ranges.emplace_back(begin, end);
                                  candidates += static_cast<std::size_t>(end - begin);
                                });
  if (s.d2.size() < candidates) {
    s.d2.resize(2 * candidates);
    s.c.resize(2 * candidates);
    s.bin.resize(2 * candidates);
    s.sorted_d2.resize(2 * candidates);
    s.sorted_c.resize(2 * candidates);
  }
  // 2. Keep the points inside the largest support (branch-free compaction).
  const double largest = support[gaussians - 1];
  std::size_t kept = 0;
  for (const auto& [begin, end] : s.ranges) {
    const auto first = static_cast<std::size_t>(begin);
    const auto n = static_cast<std::size_t>(end - begin);
    double* d2 = s.sorted_d2.data();  // scratch for this range
    squared_distances(points.x.data() + first, points.y.data() + first, points.z.data() + first, n,
                      q, d2);
    for (std::size_t j = 0; j < n; ++j) {
      s.d2[kept] = d2[j];
      s.c[kept] = points.curvature[first + j];
      kept += d2[j] < largest ? 1 : 0;
    }
  }
  // 3. Bin b = the smallest support holding the point; Gaussian b then sums
  //    the prefix of bins 0..b. One vectorised pass per threshold.
  count_bins(s.d2.data(), kept, support, gaussians - 1, s.bin.data());
  s.bin_start.assign(gaussians + 1, 0);
  for (std::size_t j = 0; j < kept; ++j) ++s.bin_start[static_cast<std::size_t>(s.bin[j]) + 1];
  for (std::size_t b = 1; b <= gaussians; ++b) s.bin_start[b] += s.bin_start[b - 1];
  for (std::size_t j = 0; j < kept; ++j) {
    const std::size_t at = s.bin_start[static_cast<std::size_t>(s.bin[j])]++;
    s.sorted_d2[at] = s.d2[j];
    s.sorted_c[at] = s.c[j];
  }
  // bin_start[b] now holds the end of bin b: the prefix length of Gaussian b.
  s.means.resize(gaussians);
  for (std::size_t b = 0; b < gaussians; ++b)
    s.means[b] =
        weighted_mean(s.sorted_d2.data(), s.sorted_c.data(), s.bin_start[b], g.exponent_scale[b]);
  for (std::size_t i = 0; i < g.fine.size(); ++i)
    maps[i][out] = std::abs(s.means[static_cast<std::size_t>(g.fine[i])] -
                            s.means[static_cast<std::size_t>(g.coarse[i])]);
}

}  // namespace

struct SaliencySolver::State {
  SaliencyParams params;
  Faces F;
  Vertices V;
  VertexAdjacency adjacency;
  GaussianSet gaussians;
  PointGrid grid;
  Eigen::VectorXd curvature;
  SortedPoints points;

  void rebuild_grid() {
    // Cells of half the largest support: a query visits about 5 x 5 x 5
    // cells, a good balance of wasted candidates and range overhead.
    grid = PointGrid(V, 0.5 * std::sqrt(gaussians.support_squared.back()));
  }
  void sort_points() {
    const std::size_t n = grid.order().size();
    points.x.resize(n);
    points.y.resize(n);
    points.z.resize(n);
    points.curvature.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const int v = grid.order()[k];
      points.x[k] = V(v, 0);
      points.y[k] = V(v, 1);
      points.z[k] = V(v, 2);
      points.curvature[k] = curvature[v];
    }
  }

  /// Raw maps at `queries` (sorted positions), written at `slots`.
  SaliencyResult run(const std::vector<std::pair<int, Eigen::Index>>& queries, Eigen::Index n,
                     Progress* progress) const {
    SaliencyResult result;
    detail::describe_scales(gaussians, result);
    result.per_scale.assign(gaussians.fine.size(), Eigen::VectorXd::Zero(n));
    if (progress) progress->stage("saliency", static_cast<std::int64_t>(queries.size()));
    std::atomic<std::int64_t> done{0};
    const auto count = static_cast<std::int64_t>(queries.size());
#pragma omp parallel
    {
      Scratch scratch;
#pragma omp for schedule(dynamic, 32)
      for (std::int64_t k = 0; k < count; ++k) {
        const auto [v, slot] = queries[static_cast<std::size_t>(k)];
        const double q[3] = {V(v, 0), V(v, 1), V(v, 2)};
        saliency_at(grid, points, gaussians, q, scratch, result.per_scale, slot);
        const std::int64_t finished = ++done;
        bool main_thread = true;
#ifdef _OPENMP
        main_thread = omp_get_thread_num() == 0;
#endif
        if (progress && main_thread && finished % 1024 == 0) progress->advance(finished);
      }
    }
    if (progress) progress->advance(count);
    return result;
  }
};

SaliencySolver::SaliencySolver(const Mesh& mesh, SaliencyParams params)
    : state_(std::make_unique<State>()) {
  state_->params = std::move(params);
  state_->F = mesh.F;
  state_->V = mesh.V;
  state_->gaussians = detail::gaussian_set(mesh.V, state_->params);
  state_->params.base_scale = state_->gaussians.base_scale;  // fixed from now on
  state_->adjacency = vertex_adjacency(mesh.F, mesh.vertex_count());
  state_->rebuild_grid();
  state_->curvature = mean_curvature(mesh.V, mesh.F);
  state_->sort_points();
}

SaliencySolver::~SaliencySolver() = default;
SaliencySolver::SaliencySolver(SaliencySolver&&) noexcept = default;
SaliencySolver& SaliencySolver::operator=(SaliencySolver&&) noexcept = default;

void SaliencySolver::set_positions(const Vertices& V) {
  if (V.rows() != state_->V.rows())
    throw std::invalid_argument("SaliencySolver::set_positions: vertex count changed");
  state_->V = V;
  state_->rebuild_grid();
  state_->curvature = mean_curvature(state_->V, state_->F);
  state_->sort_points();
}

void SaliencySolver::set_curvature(const Eigen::VectorXd& curvature) {
  if (curvature.size() != state_->V.rows())
    throw std::invalid_argument("SaliencySolver::set_curvature: one value per vertex expected");
  state_->curvature = curvature;
  state_->sort_points();
}

double SaliencySolver::base_scale() const {
  return state_->gaussians.base_scale;
}

SaliencyResult SaliencySolver::compute(Progress* progress) const {
  const Eigen::Index n = state_->V.rows();
  std::vector<std::pair<int, Eigen::Index>> queries(static_cast<std::size_t>(n));
  // Grid order keeps consecutive queries' neighbourhoods in cache.
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const int v = state_->grid.order()[k];
    queries[k] = {v, v};
  }
  SaliencyResult result = state_->run(queries, n, progress);
  normalise_saliency(state_->adjacency, state_->params.local_maximum_floor, result);
  return result;
}

SaliencyResult SaliencySolver::compute_subset(std::span<const int> vertices,
                                              Progress* progress) const {
  const Eigen::Index n = state_->V.rows();
  std::vector<std::pair<int, Eigen::Index>> queries;
  queries.reserve(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (vertices[i] < 0 || vertices[i] >= n)
      throw std::out_of_range("SaliencySolver::compute_subset: vertex index out of range");
    queries.emplace_back(vertices[i], static_cast<Eigen::Index>(i));
  }
  std::sort(queries.begin(), queries.end(), [&](const auto& a, const auto& b) {
    return state_->grid.rank()[static_cast<std::size_t>(a.first)] <
           state_->grid.rank()[static_cast<std::size_t>(b.first)];
  });
  SaliencyResult result =
      state_->run(queries, static_cast<Eigen::Index>(vertices.size()), progress);
  normalise_saliency(detail::restrict_adjacency(state_->adjacency, vertices, n),
                     state_->params.local_maximum_floor, result);
  return result;
}

SaliencyResult mesh_saliency(const Mesh& mesh, const SaliencyParams& params) {
  return SaliencySolver(mesh, params).compute();
}

SaliencyResult mesh_saliency_subset(const Mesh& mesh, std::span<const int> vertices,
                                    const SaliencyParams& params) {
  return SaliencySolver(mesh, params).compute_subset(vertices);
}

}  // namespace persuade::filter
