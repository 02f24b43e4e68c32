#include "persuade/filter/topology.hpp"

#include <algorithm>
#include <atomic>

namespace persuade::filter {

VertexAdjacency vertex_adjacency(const Faces& F, Eigen::Index vertex_count) {
  const auto n = static_cast<std::size_t>(vertex_count);
  std::vector<std::int64_t> degree(n + 1, 0);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) degree[static_cast<std::size_t>(F(f, k)) + 1] += 2;
  for (std::size_t v = 1; v <= n; ++v) degree[v] += degree[v - 1];
  std::vector<int> all(static_cast<std::size_t>(degree[n]));
  std::vector<std::int64_t> fill(degree.begin(), degree.end() - 1);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const auto v = static_cast<std::size_t>(F(f, k));
      all[static_cast<std::size_t>(fill[v]++)] = F(f, (k + 1) % 3);
      all[static_cast<std::size_t>(fill[v]++)] = F(f, (k + 2) % 3);
    }
  }
  VertexAdjacency adjacency;
  adjacency.offsets.assign(n + 1, 0);
  adjacency.indices.reserve(all.size() / 2);
  for (std::size_t v = 0; v < n; ++v) {
    const auto begin = all.begin() + degree[v];
    const auto end = all.begin() + degree[v + 1];
    std::sort(begin, end);
    const auto last = std::unique(begin, end);
    adjacency.indices.insert(adjacency.indices.end(), begin, last);
    adjacency.offsets[v + 1] = static_cast<std::int64_t>(adjacency.indices.size());
  }
  return adjacency;
}

VertexFaces vertex_faces(const Faces& F, Eigen::Index vertex_count) {
  const auto n = static_cast<std::size_t>(vertex_count);
  const Eigen::Index faces = F.rows();
  VertexFaces around;
  around.offsets.assign(n + 1, 0);
  // Counted and filled on all threads with atomic slots, then each list is
  // sorted: ascending face order, exactly what one thread filling the faces
  // in order would give.
  std::vector<std::atomic<int>> count(n);
#pragma omp parallel for
  for (Eigen::Index f = 0; f < faces; ++f)
    for (int k = 0; k < 3; ++k)
      count[static_cast<std::size_t>(F(f, k))].fetch_add(1, std::memory_order_relaxed);
  for (std::size_t v = 0; v < n; ++v) {
    around.offsets[v + 1] = around.offsets[v] + count[v].load(std::memory_order_relaxed);
    count[v].store(around.offsets[v], std::memory_order_relaxed);
  }
  around.indices.resize(static_cast<std::size_t>(around.offsets[n]));
#pragma omp parallel for
  for (Eigen::Index f = 0; f < faces; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int slot =
          count[static_cast<std::size_t>(F(f, k))].fetch_add(1, std::memory_order_relaxed);
      around.indices[static_cast<std::size_t>(slot)] = static_cast<int>(f);
    }
  }
  const auto vertices = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static, 4096)
  for (std::int64_t v = 0; v < vertices; ++v) {
    std::sort(around.indices.begin() + around.offsets[static_cast<std::size_t>(v)],
              around.indices.begin() + around.offsets[static_cast<std::size_t>(v) + 1]);
  }
  return around;
}

}  // namespace persuade::filter
