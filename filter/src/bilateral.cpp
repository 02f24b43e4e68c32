#include "persuade/filter/bilateral.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "fast_exp.hpp"
#include "persuade/filter/detail/candidate_scan.hpp"
#include "persuade/filter/mesh_check.hpp"
#include "persuade/filter/neighbors.hpp"

namespace persuade::filter {
namespace {

// Candidate lists reach 2σ_c (1 + margin); vertices may then move up to
// margin·σ_c before the lists must be rebuilt.
constexpr double kMargin = 0.05;
// Lists are padded to a multiple of the kernel's vector width (8 floats)
// with a sentinel point far outside every ball: its mask is 0, so it adds
// exact zeros, and the kernel loops never run their scalar remainders
// (which took about a third of the kernel's time on 80-long lists).
constexpr std::size_t kPad = 8;

double resolve_sigma_c(const Vertices& V, const BilateralParams& params) {
  return params.sigma_c > 0 ? params.sigma_c : default_sigma_c(V);
}

struct Scratch {
  std::vector<float> t, h, m;
  void fit(std::size_t n) {
    if (t.size() < n) {
      t.resize(n);
      h.resize(n);
      m.resize(n);
    }
  }
};

// One vertex's displacement from its candidates (local indices). Written so
// that GCC vectorises both loops (gathers, then the exp).
struct KernelArgs {
  const float* x;
  const float* y;
  const float* z;
  float radius2;        // (2σ_c)²
  float inv_2sc2;       // 1 / 2σ_c²
  float fixed_sigma_f;  // <= 0: per-vertex std-dev
};

__attribute__((target_clones("arch=x86-64-v3", "default"))) float vertex_displacement(
    const KernelArgs& a, int self, const float n[3], const int* candidates, int count, float* bt,
    float* bh, float* bm) {
  const float xi = a.x[self], yi = a.y[self], zi = a.z[self];
  float inside = 0, sum_h = 0;
#pragma omp simd reduction(+ : inside, sum_h)
  for (int k = 0; k < count; ++k) {
    const int j = candidates[k];
    const float dx = xi - a.x[j], dy = yi - a.y[j], dz = zi - a.z[j];
    const float t = dx * dx + dy * dy + dz * dz;
    const float h = n[0] * dx + n[1] * dy + n[2] * dz;
    const float m = t < a.radius2 ? 1.0f : 0.0f;
    bt[k] = t;
    bh[k] = h;
    bm[k] = m;
    inside += m;
    sum_h += m * h;
  }
  if (inside == 0) return 0.0f;
  float inv_2sf2 = 0.0f;
  if (a.fixed_sigma_f > 0) {
    inv_2sf2 = 1.0f / (2.0f * a.fixed_sigma_f * a.fixed_sigma_f);
  } else {
    const float mean = sum_h / inside;
    float var = 0;
#pragma omp simd reduction(+ : var)
    for (int k = 0; k < count; ++k) var += bm[k] * (bh[k] - mean) * (bh[k] - mean);
    var /= inside;
    inv_2sf2 = var > 0 ? 0.5f / var : 0.0f;
  }
  // Weights relative to the largest one: with a small σ_f every raw weight
  // can underflow while their ratios are still well defined.
  float top = -3.0e38f;
#pragma omp simd reduction(max : top)
  for (int k = 0; k < count; ++k) {
    const float e = -(bt[k] * a.inv_2sc2 + bh[k] * bh[k] * inv_2sf2);
    bt[k] = bm[k] > 0 ? e : -3.0e38f;
    top = top > bt[k] ? top : bt[k];
  }
  float sw = 0, swh = 0;
#pragma omp simd reduction(+ : sw, swh)
  for (int k = 0; k < count; ++k) {
    const float w = bm[k] * detail::fast_exp_nonpositive(bt[k] - top);
    sw += w;
    swh += w * bh[k];
  }
  return sw > 0 ? -swh / sw : 0.0f;
}

}  // namespace

double default_sigma_c(const Vertices& V) {
  return 0.003 * bounding_box_diagonal(V);
}

BilateralDisplacementSolver::BilateralDisplacementSolver(const Vertices& V,
                                                         std::span<const int> vertices,
                                                         BilateralParams params)
    : sigma_c_(resolve_sigma_c(V, params)),
      sigma_f_(params.sigma_f),
      reach_(2.0 * sigma_c_ * (1.0 + kMargin)),
      vertices_(vertices.begin(), vertices.end()) {
  build(V);
}

void BilateralDisplacementSolver::build(const Vertices& V) {
  ++builds_;
  const PointGrid grid(V, reach_);
  // Local numbers are the grid's sorted positions, so that neighbours sit
  // close together in memory; every vertex gets one (the float copies of
  // all #V positions cost less than finding which ones are within reach).
  global_ = grid.order();
  const std::vector<int>& rank = grid.rank();
  const std::vector<double>& xyz = grid.sorted_xyz();
  const std::size_t set_size = vertices_.size();
  local_of_set_.resize(set_size);
  std::vector<int> set_at_local(global_.size(), -1);
  for (std::size_t k = 0; k < set_size; ++k) {
    local_of_set_[k] = rank[static_cast<std::size_t>(vertices_[k])];
    set_at_local[static_cast<std::size_t>(local_of_set_[k])] = static_cast<int>(k);
  }
  set_order_.clear();
  set_order_.reserve(set_size);
  for (const int k : set_at_local) {
    if (k >= 0) set_order_.push_back(k);
  }
  self_at_.resize(set_size);
  for (std::size_t i = 0; i < set_size; ++i)
    self_at_[i] = local_of_set_[static_cast<std::size_t>(set_order_[i])];
  origin_ = Eigen::RowVector3d::Zero();
  if (V.rows() > 0) origin_ = V.colwise().mean();
  const detail::SortedPoints points(grid.sorted_xyz(), origin_);
  // One pass over the grid per block of kBlock set vertices (in cell order),
  // appending each list to the block's storage: no per-vertex allocation
  // and no pass to count first.
  const auto reach2 = static_cast<float>(reach_ * reach_);
  const auto sentinel = static_cast<int>(global_.size());
  const std::size_t block_count = (set_size + kBlock - 1) / kBlock;
  blocks_.assign(block_count, CandidateBlock{});
  const auto blocks = static_cast<std::int64_t>(block_count);
  std::int64_t total = 0;
#pragma omp parallel reduction(+ : total)
  {
    std::vector<int> scratch(1024);
    double per_vertex = 96;  // expected list length, learned per thread
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t b = 0; b < blocks; ++b) {
      CandidateBlock& block = blocks_[static_cast<std::size_t>(b)];
      const std::size_t first = static_cast<std::size_t>(b) * kBlock;
      const std::size_t len = std::min(kBlock, set_size - first);
      block.offsets.resize(len + 1);
      block.offsets[0] = 0;
      block.candidates.reserve(
          static_cast<std::size_t>(per_vertex * 1.1 * static_cast<double>(len)));
      for (std::size_t i = 0; i < len; ++i) {
        const int self = self_at_[first + i];
        const double* qd = &xyz[3 * static_cast<std::size_t>(self)];
        const auto s = static_cast<std::size_t>(self);
        const float q[3] = {points.x[s], points.y[s], points.z[s]};
        std::size_t found = 0;
        grid.for_each_candidate_range(qd, reach_, [&](std::int64_t begin, std::int64_t end) {
          const auto range = static_cast<std::size_t>(end - begin);
          if (scratch.size() < found + range + 8) scratch.resize(2 * (found + range + 8));
          found = detail::collect_candidates(points, static_cast<int>(begin), static_cast<int>(end),
                                             q, reach2, self, scratch.data(), found);
        });
        // Ascending: ranges come in increasing cell order.
        block.candidates.insert(block.candidates.end(), scratch.begin(),
                                scratch.begin() + static_cast<std::ptrdiff_t>(found));
        block.candidates.resize(block.candidates.size() + (kPad - found % kPad) % kPad, sentinel);
        block.offsets[i + 1] = static_cast<int>(block.candidates.size());
      }
      per_vertex = static_cast<double>(block.candidates.size()) / static_cast<double>(len);
      total += static_cast<std::int64_t>(block.candidates.size());
    }
  }
  candidate_count_ = total;
  built_at_ = V;
  // The sentinel (local index #V): farther from every vertex than the
  // bounding box's diagonal plus the reach, and still small enough for
  // float squares.
  const double far = V.rows() > 0 ? 4.0 * bounding_box_diagonal(V) + 4.0 * reach_ : 1.0;
  x_.assign(global_.size() + 1, static_cast<float>(far));
  y_.assign(global_.size() + 1, 0.0f);
  z_.assign(global_.size() + 1, 0.0f);
  normals_.resize(3 * set_size);
}

void BilateralDisplacementSolver::compute(const Vertices& V, const RowVectors3& N,
                                          Eigen::VectorXd& d) {
  const auto locals = static_cast<Eigen::Index>(global_.size());
  const auto set_size = static_cast<Eigen::Index>(vertices_.size());
  if (N.rows() != set_size) {
    throw std::invalid_argument("BilateralDisplacementSolver: one normal per vertex of the set");
  }
  double moved2 = 0;
#pragma omp parallel for reduction(max : moved2)
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    moved2 = std::max(moved2, (V.row(v) - built_at_.row(v)).squaredNorm());
  }
  if (std::sqrt(moved2) > kMargin * sigma_c_) build(V);
#pragma omp parallel for
  for (Eigen::Index l = 0; l < locals; ++l) {
    const int v = global_[static_cast<std::size_t>(l)];
    x_[static_cast<std::size_t>(l)] = static_cast<float>(V(v, 0) - origin_[0]);
    y_[static_cast<std::size_t>(l)] = static_cast<float>(V(v, 1) - origin_[1]);
    z_[static_cast<std::size_t>(l)] = static_cast<float>(V(v, 2) - origin_[2]);
  }
  // Normals in processing order, so the kernel loop reads them in sequence.
#pragma omp parallel for
  for (Eigen::Index i = 0; i < set_size; ++i) {
    const Eigen::Index k = set_order_[static_cast<std::size_t>(i)];
    for (int c = 0; c < 3; ++c)
      normals_[static_cast<std::size_t>(3 * i + c)] = static_cast<float>(N(k, c));
  }
  const float two_sc = static_cast<float>(2.0 * sigma_c_);
  const KernelArgs args{x_.data(),
                        y_.data(),
                        z_.data(),
                        two_sc * two_sc,
                        static_cast<float>(1.0 / (2.0 * sigma_c_ * sigma_c_)),
                        static_cast<float>(sigma_f_)};
  d.resize(static_cast<Eigen::Index>(vertices_.size()));
  const auto blocks = static_cast<std::int64_t>(blocks_.size());
#pragma omp parallel
  {
    Scratch scratch;
#pragma omp for schedule(dynamic, 1)
    for (std::int64_t b = 0; b < blocks; ++b) {
      const CandidateBlock& block = blocks_[static_cast<std::size_t>(b)];
      const std::size_t first = static_cast<std::size_t>(b) * kBlock;
      for (std::size_t i = 0; i + 1 < block.offsets.size(); ++i) {
        // Everything read here is in processing (cell) order: reading N and
        // the set's arrays in vertex order cost a cache miss each, ~20 % of
        // the kernel's time at 650 K vertices.
        const auto self = static_cast<std::size_t>(self_at_[first + i]);
        const float* n = &normals_[3 * (first + i)];
        const int begin = block.offsets[i];
        const int size = block.offsets[i + 1] - begin;
        scratch.fit(static_cast<std::size_t>(size));
        d[set_order_[first + i]] =
            vertex_displacement(args, static_cast<int>(self), n, block.candidates.data() + begin,
                                size, scratch.t.data(), scratch.h.data(), scratch.m.data());
      }
    }
  }
}

Eigen::VectorXd bilateral_displacement(const Mesh& mesh, BilateralParams params) {
  std::vector<int> all(static_cast<std::size_t>(mesh.V.rows()));
  std::iota(all.begin(), all.end(), 0);
  BilateralDisplacementSolver solver(mesh.V, all, params);
  Eigen::VectorXd d;
  solver.compute(mesh.V, vertex_normals(mesh), d);
  return d;
}

Eigen::VectorXd bilateral_displacement_reference(const Vertices& V, const RowVectors3& N,
                                                 std::span<const int> vertices,
                                                 BilateralParams params) {
  const double sigma_c = resolve_sigma_c(V, params);
  const PointGrid grid(V, 2.0 * sigma_c);
  Eigen::VectorXd d(static_cast<Eigen::Index>(vertices.size()));
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    const int v = vertices[k];
    const Eigen::RowVector3d p = V.row(v), n = N.row(v);
    std::vector<double> t, h;
    for (int q : grid.within(p.transpose(), 2.0 * sigma_c)) {
      if (q == v) continue;
      const Eigen::RowVector3d diff = p - V.row(q);
      t.push_back(diff.squaredNorm());
      h.push_back(n.dot(diff));
    }
    double sigma_f2 = params.sigma_f * params.sigma_f;
    if (params.sigma_f <= 0 && !h.empty()) {
      const double mean = std::accumulate(h.begin(), h.end(), 0.0) / static_cast<double>(h.size());
      sigma_f2 = 0;
      for (double x : h) sigma_f2 += (x - mean) * (x - mean);
      sigma_f2 /= static_cast<double>(h.size());
    }
    std::vector<double> exponent(t.size());
    double top = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double feature = sigma_f2 > 0 ? h[i] * h[i] / (2 * sigma_f2) : 0.0;
      exponent[i] = -t[i] / (2 * sigma_c * sigma_c) - feature;
      top = std::max(top, exponent[i]);
    }
    double sw = 0, swh = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      const double w = std::exp(exponent[i] - top);
      sw += w;
      swh += w * h[i];
    }
    d[static_cast<Eigen::Index>(k)] = sw > 0 ? -swh / sw : 0.0;
  }
  return d;
}

}  // namespace persuade::filter
