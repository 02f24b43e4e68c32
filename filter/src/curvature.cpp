#include "persuade/filter/curvature.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "persuade/filter/mesh_check.hpp"

namespace persuade::filter {
namespace {

/// The three cotangents of a triangle's angles (at corners 0, 1, 2), or
/// nothing for a zero-area triangle, whose angles are undefined.
struct TriangleCotangents {
  bool valid = false;
  double cot[3] = {0, 0, 0};
  double area = 0;
};

TriangleCotangents cotangents(const Eigen::Vector3d p[3], double area_floor) {
  TriangleCotangents t;
  const Eigen::Vector3d cross = (p[1] - p[0]).cross(p[2] - p[0]);
  const double twice_area = cross.norm();
  t.area = 0.5 * twice_area;
  if (!(twice_area > 1e-300) || t.area <= area_floor) return t;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d u = p[(k + 1) % 3] - p[k];
    const Eigen::Vector3d w = p[(k + 2) % 3] - p[k];
    t.cot[k] = u.dot(w) / twice_area;
  }
  t.valid = true;
  return t;
}

double area_floor_for(const Vertices& V) {
  const double diagonal = bounding_box_diagonal(V);
  return 1e-14 * diagonal * diagonal;
}

void corners_of(const Vertices& V, const Faces& F, Eigen::Index f, Eigen::Vector3d p[3]) {
  for (int k = 0; k < 3; ++k) p[k] = V.row(F(f, k));
}

/// Calls visit(f, corners, cotangents) for every face with a nonzero area.
template <class Visit>
void for_each_valid_triangle(const Vertices& V, const Faces& F, Visit&& visit) {
  const double floor = area_floor_for(V);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    Eigen::Vector3d p[3];
    corners_of(V, F, f, p);
    const TriangleCotangents t = cotangents(p, floor);
    if (t.valid) visit(f, p, t);
  }
}

}  // namespace

Eigen::SparseMatrix<double> cotangent_laplacian(const Vertices& V, const Faces& F) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(F.rows()) * 12);
  for_each_valid_triangle(V, F,
                          [&](Eigen::Index f, const Eigen::Vector3d*, const TriangleCotangents& t) {
                            for (int k = 0; k < 3; ++k) {
                              // The angle at corner k is opposite the edge (k+1, k+2).
                              const int i = F(f, (k + 1) % 3);
                              const int j = F(f, (k + 2) % 3);
                              const double w = 0.5 * t.cot[k];
                              entries.emplace_back(i, j, w);
                              entries.emplace_back(j, i, w);
                              entries.emplace_back(i, i, -w);
                              entries.emplace_back(j, j, -w);
                            }
                          });
  Eigen::SparseMatrix<double> L(V.rows(), V.rows());
  L.setFromTriplets(entries.begin(), entries.end());
  return L;
}

Eigen::VectorXd mixed_voronoi_areas(const Vertices& V, const Faces& F) {
  Eigen::VectorXd areas = Eigen::VectorXd::Zero(V.rows());
  for_each_valid_triangle(
      V, F, [&](Eigen::Index f, const Eigen::Vector3d* p, const TriangleCotangents& t) {
        int obtuse = -1;
        for (int k = 0; k < 3; ++k)
          if (t.cot[k] < 0) obtuse = k;
        for (int k = 0; k < 3; ++k) {
          double a;
          if (obtuse < 0) {
            // Voronoi region of corner k: (|k,k+1|^2 cot(k+2) + |k,k+2|^2 cot(k+1)) / 8.
            const double e1 = (p[(k + 1) % 3] - p[k]).squaredNorm();
            const double e2 = (p[(k + 2) % 3] - p[k]).squaredNorm();
            a = (e1 * t.cot[(k + 2) % 3] + e2 * t.cot[(k + 1) % 3]) / 8.0;
          } else {
            a = k == obtuse ? t.area / 2.0 : t.area / 4.0;
          }
          areas[F(f, k)] += a;
        }
      });
  return areas;
}

RowVectors3 mean_curvature_normal(const Vertices& V, const Faces& F) {
  RowVectors3 K = RowVectors3::Zero(V.rows(), 3);
  for_each_valid_triangle(
      V, F, [&](Eigen::Index f, const Eigen::Vector3d* p, const TriangleCotangents& t) {
        for (int k = 0; k < 3; ++k) {
          const int a = (k + 1) % 3;
          const int b = (k + 2) % 3;
          const Eigen::RowVector3d edge = (p[a] - p[b]).transpose() * t.cot[k];
          K.row(F(f, a)) += edge;
          K.row(F(f, b)) -= edge;
        }
      });
  const Eigen::VectorXd areas = mixed_voronoi_areas(V, F);
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    // K = (1 / 2A) sum_j (cot a + cot b)(v - v_j); the loop above summed
    // cot * (v - v_j) once per triangle, i.e. the bracket.
    if (areas[v] > 0)
      K.row(v) /= 2.0 * areas[v];
    else
      K.row(v).setZero();
  }
  return K;
}

Eigen::VectorXd mean_curvature(const Vertices& V, const Faces& F) {
  const RowVectors3 K = mean_curvature_normal(V, F);
  const RowVectors3 N = vertex_normals(V, F);
  return 0.5 * (K.cwiseProduct(N)).rowwise().sum();
}

}  // namespace persuade::filter
