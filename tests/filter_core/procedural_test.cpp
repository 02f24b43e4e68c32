#include <gtest/gtest.h>

#include "persuade/filter/curvature.hpp"
#include "persuade/filter/mesh_check.hpp"
#include "persuade/filter/procedural.hpp"

namespace persuade::filter {
namespace {

void expect_clean(const Mesh& mesh, const std::string& name, bool closed) {
  validate_mesh(mesh, name);
  const MeshDiagnostics d = diagnose_mesh(mesh);
  EXPECT_EQ(d.zero_area_faces, 0) << name;
  EXPECT_EQ(d.isolated_vertices, 0) << name;
  EXPECT_EQ(d.non_manifold_edges, 0) << name;
  if (closed) {
    EXPECT_EQ(d.boundary_edges, 0) << name;
  }
}

TEST(Procedural, IcosphereLevelForRoundsUp) {
  EXPECT_EQ(icosphere_level_for(12), 0);
  EXPECT_EQ(icosphere_level_for(13), 1);
  EXPECT_EQ(icosphere_level_for(40962), 6);
  EXPECT_EQ(icosphere_level_for(40963), 7);
}

TEST(Procedural, GolfBallHasDimplesOfTheRequestedDepth) {
  GolfBallParams params;
  params.min_vertices = 10000;
  const Mesh ball = golf_ball(params);
  EXPECT_EQ(ball.vertex_count(), 10242);
  expect_clean(ball, "golf ball", true);
  const Eigen::VectorXd radius = ball.V.rowwise().norm();
  EXPECT_NEAR(radius.maxCoeff(), 1.0, 1e-12);  // undimpled skin
  EXPECT_GT(radius.minCoeff(), 1.0 - params.dimple_depth - 1e-12);
  EXPECT_LT(radius.minCoeff(), 1.0 - 0.8 * params.dimple_depth);  // dimple floors are sampled
  // Dimples are concave: curvature goes negative somewhere, the skin is +1.
  const Eigen::VectorXd H = mean_curvature(ball);
  EXPECT_LT(H.minCoeff(), 0.0);
}

TEST(Procedural, GeneratorsAreDeterministic) {
  EXPECT_EQ(golf_ball({.min_vertices = 2000}).V, golf_ball({.min_vertices = 2000}).V);
  EXPECT_EQ(relief({.min_vertices = 5000}).V, relief({.min_vertices = 5000}).V);
  EXPECT_EQ(creatures({.min_vertices = 2000}).V, creatures({.min_vertices = 2000}).V);
}

TEST(Procedural, ReliefIsASlabWithThreeRaisedFiguresInARow) {
  const Mesh slab = relief({.min_vertices = 20000});
  EXPECT_GE(slab.vertex_count(), 20000);
  expect_clean(slab, "relief", false);
  EXPECT_GE(slab.V.col(2).minCoeff(), 0.0);
  // The tallest point of each third of the slab is a raised figure.
  for (int k = 0; k < 3; ++k) {
    double top = 0;
    for (Eigen::Index v = 0; v < slab.vertex_count(); ++v)
      if (slab.V(v, 0) >= k && slab.V(v, 0) < k + 1) top = std::max(top, slab.V(v, 2));
    EXPECT_GT(top, 0.08) << "figure " << k;
  }
  // The slab's corners are flat.
  EXPECT_EQ(slab.V(0, 2), 0.0);
}

TEST(Procedural, CreaturesAreThreeClosedBodiesInARow) {
  const Mesh row = creatures({.min_vertices = 3 * 2562});
  EXPECT_EQ(row.vertex_count(), 3 * 2562);
  expect_clean(row, "creatures", true);
  for (int k = 0; k < 3; ++k) {
    const double centre_x = row.V.middleRows(k * 2562, 2562).col(0).mean();
    EXPECT_NEAR(centre_x, 3.2 * (k - 1), 0.3) << "creature " << k;
  }
}

}  // namespace
}  // namespace persuade::filter
