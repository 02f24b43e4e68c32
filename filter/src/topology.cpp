#include "persuade/filter/topology.hpp"

#include <algorithm>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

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
  // Each thread counts, then fills, the same contiguous range of faces (two
  // static-schedule loops of one parallel region get the same assignment),
  // starting each vertex's list after the slots of the threads before it:
  // every list comes out in ascending face order, exactly as one thread
  // filling the faces in order would give, with no atomics and no sort.
  std::vector<std::vector<int>> slot;
#pragma omp parallel
  {
    int thread = 0, team = 1;
#ifdef _OPENMP
    thread = omp_get_thread_num();
    team = omp_get_num_threads();
#endif
#pragma omp single
    slot.assign(static_cast<std::size_t>(team), std::vector<int>(n, 0));
    std::vector<int>& mine = slot[static_cast<std::size_t>(thread)];
#pragma omp for schedule(static)
    for (Eigen::Index f = 0; f < faces; ++f)
      for (int k = 0; k < 3; ++k) ++mine[static_cast<std::size_t>(F(f, k))];
#pragma omp single
    {
      for (std::size_t v = 0; v < n; ++v) {
        int start = around.offsets[v];
        for (std::vector<int>& counts : slot) start += std::exchange(counts[v], start);
        around.offsets[v + 1] = start;
      }
      around.indices.resize(static_cast<std::size_t>(around.offsets[n]));
    }
#pragma omp for schedule(static)
    for (Eigen::Index f = 0; f < faces; ++f) {
      for (int k = 0; k < 3; ++k) {
        around.indices[static_cast<std::size_t>(mine[static_cast<std::size_t>(F(f, k))]++)] =
            static_cast<int>(f);
      }
    }
  }
  return around;
}

}  // namespace persuade::filter
