#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "persuade/core/error.hpp"
#include "persuade/filter/mesh_check.hpp"
#include "persuade/filter/procedural.hpp"
#include "persuade/filter/subdivision.hpp"

namespace persuade::filter {
namespace {

TEST(Subdivision, OneStepQuadruplesFacesAndAddsOneVertexPerEdge) {
  const Mesh mesh = icosphere(1);  // 42 vertices, 80 faces, 120 edges
  for (const auto scheme : {SubdivisionScheme::midpoint, SubdivisionScheme::loop}) {
    const Mesh fine = subdivide(mesh, scheme);
    EXPECT_EQ(fine.vertex_count(), 42 + 120);
    EXPECT_EQ(fine.face_count(), 320);
    const MeshDiagnostics d = diagnose_mesh(fine);
    EXPECT_EQ(d.boundary_edges + d.non_manifold_edges + d.isolated_vertices, 0);
  }
}

TEST(Subdivision, MidpointKeepsOldVerticesAndPutsNewOnesHalfway) {
  const Mesh mesh = icosphere(1);
  const Mesh fine = subdivide(mesh, SubdivisionScheme::midpoint);
  EXPECT_EQ(fine.V.topRows(42), mesh.V);
  // Face 0's first new corner is the midpoint of its first edge.
  const Eigen::RowVector3d expected = 0.5 * (mesh.V.row(mesh.F(0, 0)) + mesh.V.row(mesh.F(0, 1)));
  EXPECT_LT((fine.V.row(fine.F(0, 1)) - expected).norm(), 1e-15);
}

TEST(Subdivision, LoopOnAPlaneStaysOnThePlaneAndCarriesAttributes) {
  Mesh mesh = grid_plane(6, 1.0);
  mesh.vertex_attributes["height"] = mesh.V.col(0);  // a linear function
  const Mesh fine = subdivide(mesh, SubdivisionScheme::loop);
  EXPECT_LT(fine.V.col(2).cwiseAbs().maxCoeff(), 1e-15);
  // Loop masks reproduce linear functions on the interior and boundary.
  EXPECT_LT((fine.vertex_attributes.at("height") - fine.V.col(0)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Subdivision, LoopShrinksTheIcosahedronTowardsItsLimitSurface) {
  const Mesh fine = subdivide(icosphere(0), SubdivisionScheme::loop);
  // An old vertex of valence 5 moves to (1 - 5 beta) v + beta * sum of its
  // neighbours, whose components along v are 1/sqrt(5) each.
  const double c = 3.0 / 8.0 + 0.25 * std::cos(2.0 * std::numbers::pi / 5.0);
  const double beta = (5.0 / 8.0 - c * c) / 5.0;
  EXPECT_NEAR(fine.V.row(0).norm(), 1.0 - 5.0 * beta + 5.0 * beta / std::sqrt(5.0), 1e-14);
}

TEST(Subdivision, SubdivideToReachesTheTarget) {
  int steps = 0;
  const Mesh fine = subdivide_to(icosphere(0), 600, SubdivisionScheme::loop, &steps);
  EXPECT_EQ(steps, 3);
  EXPECT_EQ(fine.vertex_count(), 642);
  EXPECT_THROW(subdivide_to(icosphere(0), 60'000'000), InputError);
}

}  // namespace
}  // namespace persuade::filter
