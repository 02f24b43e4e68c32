#pragma once
// Per-vertex curvature tensors and their derivatives for line drawings,
// estimated as in Rusinkiewicz, "Estimating Curvatures and Their Derivatives
// on Triangle Meshes" (3DPVT 2004): per-face least-squares fits of the second
// fundamental form from vertex-normal differences, and of the derivative
// tensor from curvature-tensor differences, averaged into vertex frames with
// Voronoi-area weights. Written from the paper.
//
// Sign convention: curvature is positive where the surface bends away from
// its normal (a sphere with outward normals has k1 = k2 = +1/R).
#include <cstdint>
#include <vector>

#include "persuade/core/vec.hpp"
#include "persuade/filter/mesh.hpp"

namespace persuade::stimulus {

struct VertexCurvature {
  Vec3 normal;    ///< unit vertex normal (Max 1999 weights)
  Vec3 e1, e2;    ///< unit principal directions, e2 = normal x e1
  double k1 = 0;  ///< principal curvature along e1 (k1 >= k2), 1 / mesh units
  double k2 = 0;
  /// Derivative of the curvature tensor in the (e1, e2) frame:
  /// C111 = a, C112 = b, C122 = c, C222 = d (1 / mesh units^2).
  double a = 0, b = 0, c = 0, d = 0;
};

/// #V entries. Vertices in no face get a zero tensor and an arbitrary frame.
/// Threads: uses OpenMP when available; pure function of the mesh.
std::vector<VertexCurvature> compute_curvature_tensors(const filter::Mesh& mesh);

/// View-dependent quantities of DeCarlo et al. 2003 at one vertex.
struct RadialCurvature {
  double kappa_r = 0;     ///< radial curvature II(w, w) / |w|^2, 1 / units
  double dw_kappa_r = 0;  ///< derivative of kappa_r along the unit radial direction, 1 / units^2
  double sin_theta = 0;   ///< |w|: sine of the angle between normal and view vector
  double cos_theta = 0;   ///< n . v (> 0 facing the camera)
};

/// kappa_r and D_w kappa_r for a vertex at `position` seen from a camera:
/// `to_eye` is the unit vector from the point towards the eye (perspective)
/// or minus the view direction (orthographic). Uses
///   D_w kappa_r = C(w, w, w) - 2 cot(theta) II(w, n x w)^2  (w unit),
/// which equals DeCarlo's C(w,w,w) + 2 K cot(theta) on the kappa_r = 0 locus.
RadialCurvature radial_curvature(const VertexCurvature& vertex, const Vec3& to_eye);

}  // namespace persuade::stimulus
