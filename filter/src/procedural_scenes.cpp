// Filler scenes for the protocol: procedural meshes unrelated to the study's
// golf balls, reliefs and creatures (see procedural.hpp).
#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

#include "persuade/filter/procedural.hpp"

namespace persuade::filter {
namespace {

constexpr double kTau = 2.0 * std::numbers::pi;

// An nu x nv parametric grid, (u, v) in [0, 1]^2, closed in u and/or v by
// joining the last column/row to the first (no duplicate seam vertices).
Mesh parametric_grid(int nu, int nv, bool wrap_u, bool wrap_v,
                     const std::function<Eigen::RowVector3d(double, double)>& point) {
  Mesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(nu) * nv, 3);
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const double u = wrap_u ? double(i) / nu : double(i) / (nu - 1);
      const double v = wrap_v ? double(j) / nv : double(j) / (nv - 1);
      mesh.V.row(static_cast<Eigen::Index>(j) * nu + i) = point(u, v);
    }
  }
  const int cells_u = wrap_u ? nu : nu - 1, cells_v = wrap_v ? nv : nv - 1;
  mesh.F.resize(2 * static_cast<Eigen::Index>(cells_u) * cells_v, 3);
  Eigen::Index f = 0;
  for (int j = 0; j < cells_v; ++j) {
    for (int i = 0; i < cells_u; ++i) {
      const int i1 = (i + 1) % nu, j1 = (j + 1) % nv;
      const int a = j * nu + i, b = j * nu + i1, c = j1 * nu + i, d = j1 * nu + i1;
      // Wound so the face normal is dv x du: outward for the closed scenes
      // below, +y for the terrain.
      mesh.F.row(f++) << a, d, b;
      mesh.F.row(f++) << a, c, d;
    }
  }
  return mesh;
}

// Grid dimensions with nu / nv = aspect and nu * nv >= min_vertices.
void grid_size(std::int64_t min_vertices, double aspect, int& nu, int& nv) {
  if (min_vertices < 16) throw std::invalid_argument("procedural scene: too few vertices");
  nv = std::max(4, static_cast<int>(std::ceil(std::sqrt(double(min_vertices) / aspect))));
  nu = std::max(4, static_cast<int>(std::ceil(double(min_vertices) / nv)));
}

}  // namespace

Mesh torus_knot(const SceneParams& params) {
  const int p = 2, q = 3;
  const double tube = 0.22;
  int nu = 0, nv = 0;  // u along the knot, v around the tube
  grid_size(params.min_vertices, 12.0, nu, nv);
  const auto centre = [&](double t) {
    const double a = kTau * t;
    const double r = 1.0 + 0.45 * std::cos(q * a);
    return Eigen::Vector3d(r * std::cos(p * a), 0.45 * std::sin(q * a), r * std::sin(p * a));
  };
  return parametric_grid(nu, nv, true, true, [&](double u, double v) {
    // A frame along the curve: tangent by central difference, normal from
    // the direction to the knot's axis (never parallel to the tangent here).
    const double h = 1e-4;
    const Eigen::Vector3d c = centre(u);
    const Eigen::Vector3d tangent = (centre(u + h) - centre(u - h)).normalized();
    Eigen::Vector3d normal = Eigen::Vector3d(c.x(), 0, c.z()).normalized();
    normal = (normal - normal.dot(tangent) * tangent).normalized();
    const Eigen::Vector3d binormal = tangent.cross(normal);
    const double b = kTau * v;
    const Eigen::Vector3d x = c + tube * (std::cos(b) * normal + std::sin(b) * binormal);
    return Eigen::RowVector3d(x.transpose());
  });
}

Mesh vase(const SceneParams& params) {
  int nu = 0, nv = 0;  // u around the axis, v up
  grid_size(params.min_vertices, 2.0, nu, nv);
  return parametric_grid(nu, nv, true, false, [](double u, double v) {
    // Profile r(y) over y in [-1, 1]: a round belly, a narrow neck and a lip,
    // with eight shallow flutes around the belly.
    const double y = 2.0 * v - 1.0;
    const double belly = 0.55 * std::exp(-std::pow((y + 0.25) / 0.45, 2));
    const double lip = 0.12 * std::exp(-std::pow((y - 0.95) / 0.08, 2));
    const double flutes =
        1.0 + 0.04 * std::cos(8 * kTau * u) * std::exp(-std::pow(y + 0.25, 2) / 0.2);
    const double r = (0.22 + belly + lip) * flutes;
    const double a = kTau * u;
    return Eigen::RowVector3d(r * std::cos(a), y, r * std::sin(a));
  });
}

Mesh terrain(const SceneParams& params) {
  int nu = 0, nv = 0;
  grid_size(params.min_vertices, 1.0, nu, nv);
  return parametric_grid(nu, nv, false, false, [](double u, double v) {
    // Rolling hills: a few fixed octaves of sines (deterministic, no RNG),
    // over x, z in [-1.5, 1.5], y up.
    const double x = 3.0 * u - 1.5, z = 3.0 * v - 1.5;
    double y = 0.25 * std::sin(1.3 * x + 0.4) * std::cos(1.1 * z - 0.3);
    y += 0.12 * std::sin(2.9 * x - 1.7 * z + 1.0);
    y += 0.05 * std::sin(6.1 * x + 0.7) * std::sin(5.3 * z + 2.1);
    y += 0.02 * std::cos(13.0 * x - 11.0 * z);
    y += 0.35 * std::exp(-((x - 0.5) * (x - 0.5) + (z + 0.3) * (z + 0.3)) / 0.25);  // a peak
    return Eigen::RowVector3d(x, y, z);
  });
}

}  // namespace persuade::filter
