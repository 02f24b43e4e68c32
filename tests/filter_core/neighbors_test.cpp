#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "persuade/filter/neighbors.hpp"
#include "persuade/filter/procedural.hpp"

namespace persuade::filter {
namespace {

Vertices random_points(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  Vertices V(n, 3);
  for (int i = 0; i < n; ++i) V.row(i) << u(rng), u(rng), 0.1 * u(rng);
  return V;
}

std::vector<int> brute_force(const Vertices& V, Eigen::Index q, double radius) {
  std::vector<int> found;
  for (Eigen::Index p = 0; p < V.rows(); ++p) {
    const double dx = V(p, 0) - V(q, 0), dy = V(p, 1) - V(q, 1), dz = V(p, 2) - V(q, 2);
    if (dx * dx + dy * dy + dz * dz < radius * radius) found.push_back(static_cast<int>(p));
  }
  return found;
}

TEST(RadiusNeighbors, MatchBruteForceForSeveralRadiiAndCellSizes) {
  const Vertices V = random_points(2000, 3);
  for (const double radius : {0.01, 0.1, 0.45}) {
    for (const double cell : {radius, 0.5 * radius, 3.0 * radius}) {
      const PointGrid grid(V, cell);
      const NeighborLists lists = radius_neighbors(grid, V, radius);
      ASSERT_EQ(lists.query_count(), V.rows());
      for (Eigen::Index q = 0; q < V.rows(); q += 37) {
        std::vector<int> ours(lists.neighbors(q).begin(), lists.neighbors(q).end());
        std::sort(ours.begin(), ours.end());
        EXPECT_EQ(ours, brute_force(V, q, radius))
            << "q " << q << " r " << radius << " cell " << cell;
      }
    }
  }
}

TEST(RadiusNeighbors, QuerySubsetKeepsTheGivenOrderAndDistances) {
  const Vertices V = random_points(500, 5);
  const std::vector<int> queries = {499, 3, 250};
  const NeighborLists lists = radius_neighbors(V, 0.3, queries);
  ASSERT_EQ(lists.query_count(), 3);
  for (std::int64_t k = 0; k < 3; ++k) {
    EXPECT_EQ(static_cast<std::size_t>(lists.size(k)),
              brute_force(V, queries[static_cast<std::size_t>(k)], 0.3).size());
    for (std::int64_t j = lists.offsets[static_cast<std::size_t>(k)];
         j < lists.offsets[static_cast<std::size_t>(k + 1)]; ++j) {
      const auto p = lists.indices[static_cast<std::size_t>(j)];
      EXPECT_DOUBLE_EQ(lists.distances_squared[static_cast<std::size_t>(j)],
                       (V.row(p) - V.row(queries[static_cast<std::size_t>(k)])).squaredNorm());
    }
  }
}

TEST(PointGrid, TinyCellsAreEnlargedToBoundMemoryButStayExact) {
  const Vertices V = random_points(300, 9);
  const PointGrid grid(V, 1e-9);
  EXPECT_GT(grid.cell_size(), 1e-9);
  const Eigen::Vector3d q = V.row(10);
  std::vector<int> found = grid.within(q, 0.2);
  std::sort(found.begin(), found.end());
  EXPECT_EQ(found, brute_force(V, 10, 0.2));
}

TEST(PointGrid, OrderAndRankAreInversePermutations) {
  const Mesh mesh = icosphere(2);
  const PointGrid grid(mesh.V, 0.3);
  for (Eigen::Index v = 0; v < mesh.vertex_count(); ++v)
    EXPECT_EQ(grid.order()[static_cast<std::size_t>(grid.rank()[static_cast<std::size_t>(v)])], v);
}

TEST(PointGrid, RejectsANonPositiveCellSize) {
  EXPECT_THROW(PointGrid(random_points(10, 1), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace persuade::filter
