#pragma once
// The cotangent Laplacian, Meyer et al.'s mixed Voronoi areas and the mean
// curvature they define (Meyer, Desbrun, Schroeder & Barr, "Discrete
// differential-geometry operators for triangulated 2-manifolds", 2003).
//
// Sign convention: H is positive where the surface bends away from its
// normal, i.e. a sphere of radius R with outward normals has H = +1/R at
// every vertex (a convex bump is positive, a dimple negative).
//
// Irregular meshes: a zero-area face (|cross product| <= 1e-300 or area
// <= 1e-14 of the squared bounding-box diagonal) contributes no cotangent
// weight and no area; an isolated vertex gets H = 0; boundary and
// non-manifold edges simply sum the triangles that use them.
//
// Thread safety: pure functions; call them from any thread.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "persuade/filter/mesh.hpp"
#include "persuade/filter/normals.hpp"

namespace persuade::filter {

/// The cotangent Laplacian (libigl's sign convention: negative
/// semi-definite), L(i,j) = (cot a_ij + cot b_ij) / 2 for an edge ij whose
/// opposite angles are a_ij, b_ij, and L(i,i) = -sum_j L(i,j). Constant
/// vectors are in its null space.
///   V  #V by 3 positions, F  #F by 3 indices
///   returns  #V by #V sparse, symmetric
Eigen::SparseMatrix<double> cotangent_laplacian(const Vertices& V, const Faces& F);

/// Meyer et al.'s mixed Voronoi area of each vertex: Voronoi area inside
/// non-obtuse triangles, half the triangle area at an obtuse corner and a
/// quarter at the other corners of an obtuse triangle. They sum to the
/// surface area.
///   returns  #V, squared length units
Eigen::VectorXd mixed_voronoi_areas(const Vertices& V, const Faces& F);

/// The mean curvature normal K(v) = -(L V)(v) / A_mixed(v), which equals
/// 2 H n for a smooth surface.
///   returns  #V by 3, inverse length units; 0 at isolated vertices
RowVectors3 mean_curvature_normal(const Vertices& V, const Faces& F);

/// Signed mean curvature H(v) = K(v) . n(v) / 2 with n the unit vertex normal
/// (vertex_normals). Projecting on the normal (rather than |K| / 2 with a
/// sign) ignores the tangential part K picks up on boundaries.
///   returns  #V, inverse length units (1/R on a sphere of radius R)
Eigen::VectorXd mean_curvature(const Vertices& V, const Faces& F);
inline Eigen::VectorXd mean_curvature(const Mesh& mesh) {
  return mean_curvature(mesh.V, mesh.F);
}

}  // namespace persuade::filter
