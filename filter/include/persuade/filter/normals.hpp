#pragma once
// Per-face and per-vertex normals and areas.
//
// Thread safety: pure functions; call them from any thread (the overload
// taking VertexFaces runs on all OpenMP threads).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "persuade/filter/mesh.hpp"
#include "persuade/filter/topology.hpp"

namespace persuade::filter {

/// #rows by 3 row-major double matrix (normals, vectors per vertex or face).
using RowVectors3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Unit face normals, right-handed in the corner order (counter-clockwise
/// seen from the normal's side).
///   V  #V by 3 positions, F  #F by 3 indices
///   returns  #F by 3; a zero-area face gets (0, 0, 0)
RowVectors3 face_normals(const Vertices& V, const Faces& F);

/// (b − a) × (c − a) for face f = (a, b, c): twice its area times its unit
/// normal (the area weighting of vertex normals comes for free).
inline Eigen::RowVector3d face_cross(const Vertices& V, const Faces& F, Eigen::Index f) {
  const Eigen::RowVector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
  return (b - a).cross(c - a);
}

/// Face areas.
///   returns  #F, in squared length units of V
Eigen::VectorXd face_areas(const Vertices& V, const Faces& F);

/// Unit vertex normals: the area-weighted sum of the normals of the faces
/// around each vertex (the sum of the faces' cross products), normalised.
///   returns  #V by 3; an isolated vertex, or one whose faces cancel, gets
///            (0, 0, 0)
RowVectors3 vertex_normals(const Vertices& V, const Faces& F);
inline RowVectors3 vertex_normals(const Mesh& mesh) {
  return vertex_normals(mesh.V, mesh.F);
}
/// The same, bit for bit, on all OpenMP threads, with the faces around each
/// vertex given (for repeated calls on one connectivity).
RowVectors3 vertex_normals(const Vertices& V, const Faces& F, const VertexFaces& around);

}  // namespace persuade::filter
