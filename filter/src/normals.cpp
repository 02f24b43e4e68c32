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

RowVectors3 vertex_normals(const Vertices& V, const Faces& F) {
  RowVectors3 N = RowVectors3::Zero(V.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0));
    // The cross product's length is twice the area: area weighting for free.
    const Eigen::RowVector3d cross = (Eigen::Vector3d(V.row(F(f, 1))) - a)
                                         .cross(Eigen::Vector3d(V.row(F(f, 2))) - a)
                                         .transpose();
    for (int k = 0; k < 3; ++k) N.row(F(f, k)) += cross;
  }
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const double length = N.row(v).norm();
    if (length > 0)
      N.row(v) /= length;
    else
      N.row(v).setZero();
  }
  return N;
}

}  // namespace persuade::filter
