// The filler scenes (torus knot, vase, terrain): sizes, topology and
// orientation, checked from the meshes themselves.
#include <gtest/gtest.h>

#include <map>
#include <utility>

#include <Eigen/Geometry>

#include "persuade/filter/procedural.hpp"

namespace persuade::filter {
namespace {

// Number of faces on each undirected edge.
std::map<std::pair<int, int>, int> edge_uses(const Mesh& mesh) {
  std::map<std::pair<int, int>, int> uses;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  return uses;
}

// Signed volume by the divergence theorem: positive for outward faces.
double signed_volume(const Mesh& mesh) {
  double volume = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                          c = mesh.V.row(mesh.F(f, 2));
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

TEST(FillerScenes, TorusKnotIsClosedOutwardAndHasTheRequestedSize) {
  const Mesh knot = torus_knot({.min_vertices = 5000});
  EXPECT_GE(knot.V.rows(), 5000);
  EXPECT_LT(knot.V.rows(), 5500);
  for (const auto& [edge, count] : edge_uses(knot)) ASSERT_EQ(count, 2);
  // A tube of radius 0.22 around a curve of length L has volume pi 0.22^2 L
  // (Pappus); L = 15.337 for this (2, 3) curve (summed over 2e5 chords in
  // python), so 2.332. The 21-gon cross-section holds 98.5 % of the disc.
  EXPECT_NEAR(signed_volume(knot), 2.332 * 0.985, 0.03);
}

TEST(FillerScenes, VaseIsAnOpenTubeWithTwoBorderLoops) {
  const Mesh v = vase({.min_vertices = 4000});
  int border_edges = 0;
  for (const auto& [edge, count] : edge_uses(v)) {
    ASSERT_LE(count, 2);
    border_edges += count == 1 ? 1 : 0;
  }
  int nu = 0;  // vertices per ring: those at the bottom (y = -1)
  for (Eigen::Index i = 0; i < v.V.rows(); ++i) nu += v.V(i, 1) == -1.0 ? 1 : 0;
  EXPECT_EQ(border_edges, 2 * nu);  // the bottom and the top ring
  EXPECT_NEAR(v.V.col(1).minCoeff(), -1.0, 1e-12);
  EXPECT_NEAR(v.V.col(1).maxCoeff(), 1.0, 1e-12);
}

TEST(FillerScenes, TerrainFacesPointUp) {
  const Mesh t = terrain({.min_vertices = 2500});
  EXPECT_GE(t.V.rows(), 2500);
  for (Eigen::Index f = 0; f < t.F.rows(); ++f) {
    const Eigen::Vector3d a = t.V.row(t.F(f, 0)), b = t.V.row(t.F(f, 1)), c = t.V.row(t.F(f, 2));
    ASSERT_GT((b - a).cross(c - a).y(), 0.0) << "face " << f;
  }
  EXPECT_DOUBLE_EQ(t.V.col(0).minCoeff(), -1.5);
  EXPECT_DOUBLE_EQ(t.V.col(2).maxCoeff(), 1.5);
}

}  // namespace
}  // namespace persuade::filter
