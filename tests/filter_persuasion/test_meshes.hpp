#pragma once
// Small analytic meshes for the persuasion tests (no files needed).
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "persuade/filter/mesh.hpp"
#include "persuade/filter/procedural.hpp"

namespace persuade::filter::testing {

/// A flat n×n-quad grid in z = 0 covering [−half, half]², each quad split
/// along alternating diagonals.
inline Mesh make_grid(int n, double half) {
  Mesh m;
  m.V.resize((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      m.V.row(j * (n + 1) + i) << -half + 2 * half * i / n, -half + 2 * half * j / n, 0.0;
    }
  }
  m.F.resize(2 * n * n, 3);
  int f = 0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      if ((i + j) % 2 == 0) {
        m.F.row(f++) << a, b, d;
        m.F.row(f++) << a, d, c;
      } else {
        m.F.row(f++) << a, b, c;
        m.F.row(f++) << b, d, c;
      }
    }
  }
  return m;
}

/// Icosphere after `levels` 4:1 subdivisions (10·4^levels + 2 vertices).
inline Mesh make_icosphere(int levels, double radius = 1.0) {
  return persuade::filter::icosphere(levels, radius);
}

}  // namespace persuade::filter::testing

namespace persuade::filter::testing {

/// A golf-ball stand-in: an icosphere with `dimples` spherical-cap dimples
/// (depth `depth`, angular radius `size`) centred on a Fibonacci lattice.
inline Mesh make_dimpled_sphere(int levels, int dimples = 120, double depth = 0.015,
                                double size = 0.13) {
  Mesh m = make_icosphere(levels);
  std::vector<Eigen::RowVector3d> centres;
  const double golden = 3.14159265358979 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < dimples; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / dimples, s = std::sqrt(1.0 - z * z);
    centres.emplace_back(s * std::cos(golden * i), s * std::sin(golden * i), z);
  }
  for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
    const Eigen::RowVector3d p = m.V.row(v);
    double radius = 1.0;
    for (const auto& c : centres) {
      const double angle = std::acos(std::clamp(p.dot(c), -1.0, 1.0));
      if (angle < size) {
        const double u = angle / size;
        radius -= depth * (1 - u * u) * (1 - u * u);
      }
    }
    m.V.row(v) = p * radius;
  }
  return m;
}

}  // namespace persuade::filter::testing
