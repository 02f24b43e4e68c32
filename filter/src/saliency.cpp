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
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#include <immintrin.h>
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
__attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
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
__attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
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

/// Copies the points of (d2, c)[0, n) with d2 < threshold, in order, to
/// (out_d2, out_c); returns how many. The outputs need room for n + 8
/// values (the vector path stores whole registers). A branch would
/// mispredict on about half of the points, so both paths are branch-free.
std::size_t keep_below_scalar(const double* d2, const double* c, std::size_t n, double threshold,
                              double* out_d2, double* out_c) {
  std::size_t kept = 0;
  for (std::size_t j = 0; j < n; ++j) {
    out_d2[kept] = d2[j];
    out_c[kept] = c[j];
    kept += d2[j] < threshold ? 1 : 0;
  }
  return kept;
}

#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
// The scalar compaction above was half of the fast path's time (one
// dependent store per point); AVX-512 compresses eight points per step.
__attribute__((target("avx512f"))) std::size_t keep_below_avx512(const double* d2,
                                                                  const double* c, std::size_t n,
                                                                  double threshold,
                                                                  double* out_d2, double* out_c) {
  const __m512d limit = _mm512_set1_pd(threshold);
  std::size_t kept = 0, j = 0;
  for (; j + 8 <= n; j += 8) {
    const __m512d d = _mm512_loadu_pd(d2 + j);
    const __mmask8 inside = _mm512_cmp_pd_mask(d, limit, _CMP_LT_OQ);
    _mm512_storeu_pd(out_d2 + kept, _mm512_maskz_compress_pd(inside, d));
    _mm512_storeu_pd(out_c + kept, _mm512_maskz_compress_pd(inside, _mm512_loadu_pd(c + j)));
    kept += static_cast<std::size_t>(__builtin_popcount(inside));
  }
  if (j < n) {
    const auto tail = static_cast<__mmask8>((1u << (n - j)) - 1u);
    const __m512d d = _mm512_maskz_loadu_pd(tail, d2 + j);
    const __mmask8 inside = _mm512_mask_cmp_pd_mask(tail, d, limit, _CMP_LT_OQ);
    _mm512_storeu_pd(out_d2 + kept, _mm512_maskz_compress_pd(inside, d));
    _mm512_storeu_pd(out_c + kept,
                     _mm512_maskz_compress_pd(inside, _mm512_maskz_loadu_pd(tail, c + j)));
    kept += static_cast<std::size_t>(__builtin_popcount(inside));
  }
  return kept;
}

std::size_t keep_below(const double* d2, const double* c, std::size_t n, double threshold,
                       double* out_d2, double* out_c) {
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  return avx512 ? keep_below_avx512(d2, c, n, threshold, out_d2, out_c)
                : keep_below_scalar(d2, c, n, threshold, out_d2, out_c);
}
#else
std::size_t keep_below(const double* d2, const double* c, std::size_t n, double threshold,
                       double* out_d2, double* out_c) {
  return keep_below_scalar(d2, c, n, threshold, out_d2, out_c);
}
#endif

/// Per-thread buffers for one vertex's neighbourhood: the squared distances
/// of one candidate range, and two (d2, c) lists that the levels alternate
/// between.
struct Scratch {
  std::vector<double> range_d2;
  std::vector<double> d2[2], c[2];
  std::vector<std::pair<std::int64_t, std::int64_t>> ranges;
  std::vector<double> means;
  void fit(std::size_t n) {
    if (range_d2.size() >= n + 8) return;
    for (auto* v : {&range_d2, &d2[0], &d2[1], &c[0], &c[1]}) v->resize(2 * n + 8);
  }
};

struct SortedPoints {
  std::vector<double> x, y, z, curvature;  // in the grid's sorted order
};

/// The raw maps S_i at vertex v, written to maps[i][out].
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
  s.fit(candidates);
  // 2. Keep the points inside the largest support.
  std::size_t kept = 0;
  for (const auto& [begin, end] : s.ranges) {
    const auto first = static_cast<std::size_t>(begin);
    const auto n = static_cast<std::size_t>(end - begin);
    squared_distances(points.x.data() + first, points.y.data() + first, points.z.data() + first, n,
                      q, s.range_d2.data());
    kept += keep_below(s.range_d2.data(), points.curvature.data() + first, n,
                       support[gaussians - 1], s.d2[0].data() + kept, s.c[0].data() + kept);
  }
  // 3. From the largest Gaussian down: sum the current list, then keep the
  //    part of it inside the next smaller support (supports are nested).
  s.means.resize(gaussians);
  int current = 0;
  for (std::size_t b = gaussians; b-- > 0;) {
    const double* d2 = s.d2[current].data();
    const double* c = s.c[current].data();
    s.means[b] = weighted_mean(d2, c, kept, g.exponent_scale[b]);
    if (b == 0) break;
    kept = keep_below(d2, c, kept, support[b - 1], s.d2[1 - current].data(),
                      s.c[1 - current].data());
    current = 1 - current;
  }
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
