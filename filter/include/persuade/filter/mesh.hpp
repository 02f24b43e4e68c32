#pragma once
// The triangle mesh value type every geometry routine works on.
#include <map>
#include <string>

#include <Eigen/Core>

namespace persuade::filter {

/// Vertex positions, #V by 3, row-major so a row is one vertex's (x, y, z).
using Vertices = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
/// Triangle corner indices into Vertices, #F by 3, counter-clockwise seen
/// from outside (the normal's side).
using Faces = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct Mesh {
  Vertices V;  ///< #V by 3 vertex positions
  Faces F;     ///< #F by 3 triangle indices
  /// Per-vertex scalar attributes (each #V long), e.g. "saliency",
  /// "delta_c"; written as PLY vertex properties.
  std::map<std::string, Eigen::VectorXd> vertex_attributes;

  Eigen::Index vertex_count() const { return V.rows(); }
  Eigen::Index face_count() const { return F.rows(); }
};

}  // namespace persuade::filter
