#include "persuade/filter/normals.hpp"

namespace persuade::filter {

RowVectors3 face_normals(const Vertices& V, const Faces& F) {
  RowVectors3 N(F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0));
    const Eigen::Vector3d cross =
        (Eigen::Vector3d(V.row(F(f, 1))) - a).cross(Eigen::Vector3d(V.row(F(f, 2))) - a);
    const double length = cross.norm();
    N.row(f) = length > 0 ? Eigen::Vector3d(cross / length) : Eigen::Vector3d::Zero();
  }
  return N;
}

Eigen::VectorXd face_areas(const Vertices& V, const Faces& F) {
  Eigen::VectorXd areas(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0));
    areas[f] =
        0.5 *
        (Eigen::Vector3d(V.row(F(f, 1))) - a).cross(Eigen::Vector3d(V.row(F(f, 2))) - a).norm();
  }
  return areas;
}

namespace {

void normalise_row(RowVectors3& N, Eigen::Index v) {
  const double length = N.row(v).norm();
  if (length > 0)
    N.row(v) /= length;
  else
    N.row(v).setZero();
}

}  // namespace

RowVectors3 vertex_normals(const Vertices& V, const Faces& F) {
  RowVectors3 N = RowVectors3::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector3d cross = face_cross(V, F, f);
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += cross;
  }
  for (Eigen::Index v = 0; v < V.rows(); ++v) normalise_row(N, v);
  return N;
}

RowVectors3 vertex_normals(const Vertices& V, const Faces& F, const VertexFaces& around) {
  RowVectors3 N(V.rows(), 3);
  // Each vertex sums its faces in ascending order, as the serial loop does.
  // Every face's cross product is formed at each of its corners: cheaper
  // than first touching a #F by 3 buffer (31 MB at 1.3 M faces) per call.
#pragma omp parallel for
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    for (const int f : around.faces(v)) sum += face_cross(V, F, f);
    N.row(v) = sum;
    normalise_row(N, v);
  }
  return N;
}

}  // namespace persuade::filter
