#pragma once
// Small analytic meshes for the persuasion tests (no files needed).
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "persuade/filter/mesh.hpp"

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

/// Unit icosphere after `levels` 4:1 subdivisions (10·4^levels + 2 vertices).
inline Mesh make_icosphere(int levels, double radius = 1.0) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    const auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return midpoint[key] = static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& tri : f) {
      const int a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f = std::move(next);
  }
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = radius * v[i];
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i];
  return m;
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
