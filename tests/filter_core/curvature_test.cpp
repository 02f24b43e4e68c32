#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "mesh_test_support.hpp"
#include "persuade/filter/curvature.hpp"
#include "persuade/filter/mesh_io.hpp"
#include "persuade/filter/normals.hpp"
#include "persuade/filter/procedural.hpp"
#include "persuade/filter/topology.hpp"

namespace persuade::filter {
namespace {

/// A sphere with every vertex pushed radially by up to 5 %: irregular,
/// with obtuse triangles, but still closed and manifold.
Mesh jittered_sphere() {
  Mesh mesh = icosphere(3, 2.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(0.95, 1.05);
  for (Eigen::Index v = 0; v < mesh.vertex_count(); ++v) mesh.V.row(v) *= jitter(rng);
  return mesh;
}

std::vector<std::pair<std::string, Mesh>> test_meshes() {
  std::vector<std::pair<std::string, Mesh>> meshes = {
      {"icosphere", icosphere(3)}, {"plane", grid_plane(12, 3.0)}, {"jittered", jittered_sphere()}};
  for (const auto& path : testing::shared_meshes()) {
    if (path.filename() == "armadillo.off" || path.filename() == "fandisk.obj")
      meshes.emplace_back(path.filename().string(), read_mesh(path));
  }
  return meshes;
}

TEST(CotangentLaplacian, ConstantsAreInTheNullSpaceOfEveryTestMesh) {
  for (const auto& [name, mesh] : test_meshes()) {
    const Eigen::SparseMatrix<double> L = cotangent_laplacian(mesh.V, mesh.F);
    const Eigen::VectorXd residual = L * Eigen::VectorXd::Ones(mesh.vertex_count());
    const double scale = L.coeffs().cwiseAbs().maxCoeff();
    Eigen::Index worst = 0;
    const double largest = residual.cwiseAbs().maxCoeff(&worst);
    EXPECT_LT(largest, 1e-12 * scale) << name << " at vertex " << worst;
  }
}

TEST(CotangentLaplacian, IsSymmetric) {
  const Mesh mesh = jittered_sphere();
  const Eigen::SparseMatrix<double> L = cotangent_laplacian(mesh.V, mesh.F);
  const Eigen::SparseMatrix<double> asymmetry = L - Eigen::SparseMatrix<double>(L.transpose());
  EXPECT_LT(asymmetry.coeffs().cwiseAbs().maxCoeff(), 1e-15 * L.coeffs().cwiseAbs().maxCoeff());
}

TEST(MixedVoronoiAreas, SumToTheSurfaceArea) {
  for (const auto& [name, mesh] : test_meshes()) {
    const double total = face_areas(mesh.V, mesh.F).sum();
    EXPECT_NEAR(mixed_voronoi_areas(mesh.V, mesh.F).sum(), total, 1e-10 * total) << name;
  }
}

// Measured worst relative errors of H against 1/R on the icosphere (run
// once; the bounds keep a margin of about 5x): level 3 (642 vertices):
// 2e-5, level 5 (10242 vertices): below 5e-6.
TEST(MeanCurvature, SphereOfRadiusRHasOneOverR) {
  struct Case {
    int level;
    double tolerance;
  };
  for (const Case c : {Case{3, 1e-4}, Case{5, 1e-5}}) {
    for (const double radius : {0.5, 3.0}) {
      const Mesh mesh = icosphere(c.level, radius);
      const Eigen::VectorXd H = mean_curvature(mesh);
      Eigen::Index worst = 0;
      const double error = (H.array() * radius - 1.0).abs().maxCoeff(&worst);
      EXPECT_LT(error, c.tolerance)
          << "level " << c.level << " R " << radius << " vertex " << worst << " H " << H[worst];
    }
  }
}

TEST(MeanCurvature, InwardNormalsFlipTheSign) {
  Mesh mesh = icosphere(4, 2.0);
  mesh.F.col(1).swap(mesh.F.col(2));
  const Eigen::VectorXd H = mean_curvature(mesh);
  EXPECT_LT((H.array() + 0.5).abs().maxCoeff(), 0.01);
}

TEST(MeanCurvature, PlaneIsFlatIncludingItsBoundary) {
  Mesh mesh = grid_plane(15, 2.0);
  // Tilt the plane so that the test does not rely on z being exactly 0.
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
  mesh.V = (mesh.V * tilt.transpose()).eval();
  EXPECT_LT(mean_curvature(mesh).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(VertexNormals, PointOutwardOnTheSphere) {
  const Mesh mesh = icosphere(3);
  const RowVectors3 N = vertex_normals(mesh);
  const Eigen::VectorXd cosine = (N.cwiseProduct(mesh.V)).rowwise().sum();
  EXPECT_GT(cosine.minCoeff(), 0.999);
}

// Appends a vertex no face uses, at (5, 5, 5), and a face (a, b, a).
void add_isolated_vertex_and_face_repeating(Mesh& mesh, int a, int b) {
  const Eigen::Index n = mesh.vertex_count();
  mesh.V.conservativeResize(n + 1, 3);
  mesh.V.row(n) << 5, 5, 5;
  mesh.F.conservativeResize(mesh.face_count() + 1, 3);
  mesh.F.row(mesh.face_count() - 1) << a, b, a;
}

TEST(VertexNormals, TheParallelOverloadIsBitwiseTheSerialOne) {
  // An isolated vertex (zero normal) and a face listing one vertex twice
  // (added twice by both) included.
  Mesh mesh = jittered_sphere();
  const Eigen::Index n = mesh.vertex_count();
  add_isolated_vertex_and_face_repeating(mesh, 0, 1);
  const RowVectors3 serial = vertex_normals(mesh);
  const RowVectors3 parallel =
      vertex_normals(mesh.V, mesh.F, vertex_faces(mesh.F, mesh.vertex_count()));
  EXPECT_EQ(parallel, serial);
  EXPECT_EQ(serial.row(n).norm(), 0.0);
}

TEST(VertexFaces, EveryVertexListsItsFacesOncePerCornerInAscendingOrder) {
  // Built on several threads; must equal the plain serial construction,
  // including a face that lists a vertex twice and an isolated vertex.
  Mesh mesh = icosphere(4);
  const Eigen::Index n = mesh.vertex_count();
  add_isolated_vertex_and_face_repeating(mesh, 7, 3);
  std::vector<std::vector<int>> expected(static_cast<std::size_t>(n + 1));
  for (Eigen::Index f = 0; f < mesh.face_count(); ++f)
    for (int k = 0; k < 3; ++k)
      expected[static_cast<std::size_t>(mesh.F(f, k))].push_back(static_cast<int>(f));
  const VertexFaces around = vertex_faces(mesh.F, n + 1);
  for (Eigen::Index v = 0; v <= n; ++v) {
    const std::span<const int> got = around.faces(v);
    ASSERT_EQ(std::vector<int>(got.begin(), got.end()), expected[static_cast<std::size_t>(v)])
        << "vertex " << v;
  }
  EXPECT_TRUE(around.faces(n).empty());
  EXPECT_EQ(around.faces(7).back(), around.faces(7)[around.faces(7).size() - 2]);  // twice
}

TEST(MeanCurvature, IsolatedVertexAndZeroAreaFaceAreHandled) {
  Mesh mesh = icosphere(2);
  const Eigen::Index n = mesh.vertex_count();
  mesh.V.conservativeResize(n + 1, 3);
  mesh.V.row(n) << 5, 5, 5;
  // A sliver face with all three corners on one line, sharing no edge.
  mesh.F.conservativeResize(mesh.face_count() + 1, 3);
  mesh.V.conservativeResize(n + 4, 3);
  mesh.V.row(n + 1) << 7, 0, 0;
  mesh.V.row(n + 2) << 8, 0, 0;
  mesh.V.row(n + 3) << 9, 0, 0;
  mesh.F.row(mesh.face_count() - 1) << static_cast<int>(n + 1), static_cast<int>(n + 2),
      static_cast<int>(n + 3);
  const Eigen::VectorXd H = mean_curvature(mesh);
  EXPECT_TRUE(H.allFinite());
  EXPECT_EQ(H[n], 0.0);
  EXPECT_EQ(H[n + 2], 0.0);
  EXPECT_NEAR(H[0], 1.0, 0.05);
}

}  // namespace
}  // namespace persuade::filter
