#include "persuade/filter/neighbors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace persuade::filter {

PointGrid::PointGrid(const Vertices& V, double cell_size) {
  if (!(cell_size > 0) || !std::isfinite(cell_size))
    throw std::invalid_argument("PointGrid: cell size must be positive and finite");
  const auto n = static_cast<std::size_t>(V.rows());
  if (n == 0) return;
  const Eigen::RowVector3d lo = V.colwise().minCoeff();
  const Eigen::RowVector3d hi = V.colwise().maxCoeff();
  const double max_cells = std::max(8.0 * static_cast<double>(n), 4096.0);
  cell_ = cell_size;
  while (true) {
    double cells = 1;
    for (int axis = 0; axis < 3; ++axis) cells *= std::floor((hi[axis] - lo[axis]) / cell_) + 1;
    if (cells <= max_cells) break;
    cell_ *= std::cbrt(cells / max_cells) * 1.01;
  }
  for (int axis = 0; axis < 3; ++axis) {
    origin_[axis] = lo[axis];
    dims_[axis] = static_cast<std::int64_t>(std::floor((hi[axis] - lo[axis]) / cell_)) + 1;
  }
  std::vector<std::int64_t> cell_of(n);
  cell_start_.assign(static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2] + 1), 0);
  // The cells on all threads (the divisions are most of the work); the
  // counting sort stays serial so that a cell keeps its vertices in index
  // order.
#pragma omp parallel for
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    cell_of[static_cast<std::size_t>(i)] =
        cell_id(clamp_axis(V(i, 0), 0), clamp_axis(V(i, 1), 1), clamp_axis(V(i, 2), 2));
  }
  for (std::size_t v = 0; v < n; ++v) ++cell_start_[static_cast<std::size_t>(cell_of[v] + 1)];
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  std::vector<std::int64_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  order_.resize(n);
  rank_.resize(n);
  xyz_.resize(3 * n);
  // Counting sort keeps vertices of one cell in index order (deterministic).
  for (std::size_t v = 0; v < n; ++v) {
    const auto s = static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[v])]++);
    order_[s] = static_cast<int>(v);
    rank_[v] = static_cast<int>(s);
    for (int axis = 0; axis < 3; ++axis)
      xyz_[3 * s + static_cast<std::size_t>(axis)] = V(static_cast<Eigen::Index>(v), axis);
  }
}

std::int64_t PointGrid::clamp_axis(double coordinate, int axis) const {
  const double cell = std::floor((coordinate - origin_[axis]) / cell_);
  if (!(cell > 0)) return 0;  // also catches NaN
  return std::min<std::int64_t>(static_cast<std::int64_t>(std::min(cell, 9e18)), dims_[axis] - 1);
}

std::vector<int> PointGrid::within(const Eigen::Vector3d& q, double radius) const {
  std::vector<int> found;
  const double point[3] = {q.x(), q.y(), q.z()};
  for_each_within(point, radius, [&](int v, double) { found.push_back(v); });
  return found;
}

NeighborLists radius_neighbors(const Vertices& V, double radius, std::span<const int> queries) {
  const PointGrid grid(V, radius > 0 ? radius : 1.0);
  return radius_neighbors(grid, V, radius, queries);
}

NeighborLists radius_neighbors(const PointGrid& grid, const Vertices& V, double radius,
                               std::span<const int> queries) {
  const std::int64_t count = queries.empty() ? V.rows() : static_cast<std::int64_t>(queries.size());
  int threads = 1;
#ifdef _OPENMP
  threads = std::max(1, omp_get_max_threads());
#endif
  struct Block {
    std::vector<std::int64_t> sizes;
    std::vector<int> indices;
    std::vector<double> d2;
  };
  std::vector<Block> blocks(static_cast<std::size_t>(threads));
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int t = 0; t < threads; ++t) {
    Block& block = blocks[static_cast<std::size_t>(t)];
    const std::int64_t begin = count * t / threads;
    const std::int64_t end = count * (t + 1) / threads;
    for (std::int64_t q = begin; q < end; ++q) {
      const Eigen::Index v = queries.empty() ? q : queries[static_cast<std::size_t>(q)];
      const double point[3] = {V(v, 0), V(v, 1), V(v, 2)};
      std::int64_t found = 0;
      grid.for_each_within(point, radius, [&](int p, double d2) {
        block.indices.push_back(p);
        block.d2.push_back(d2);
        ++found;
      });
      block.sizes.push_back(found);
    }
  }
  NeighborLists lists;
  lists.offsets.reserve(static_cast<std::size_t>(count) + 1);
  lists.offsets.push_back(0);
  std::size_t total = 0;
  for (const Block& block : blocks) total += block.indices.size();
  lists.indices.reserve(total);
  lists.distances_squared.reserve(total);
  for (Block& block : blocks) {
    for (const std::int64_t s : block.sizes) lists.offsets.push_back(lists.offsets.back() + s);
    lists.indices.insert(lists.indices.end(), block.indices.begin(), block.indices.end());
    lists.distances_squared.insert(lists.distances_squared.end(), block.d2.begin(), block.d2.end());
    block = Block{};
  }
  return lists;
}

}  // namespace persuade::filter
