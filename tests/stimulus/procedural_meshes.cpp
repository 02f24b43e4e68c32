#include "procedural_meshes.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

namespace persuade::testing {

filter::Mesh make_sphere(double radius, int subdivisions, double cx, double cy, double cz) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    const auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[std::size_t(a)] + v[std::size_t(b)]).normalized());
      const int index = int(v.size()) - 1;
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(f.size() * 4);
    for (const auto& tri : f) {
      const int a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f = std::move(next);
  }
  filter::Mesh mesh;
  mesh.V.resize(Eigen::Index(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) {
    mesh.V.row(Eigen::Index(i)) << cx + radius * v[i].x(), cy + radius * v[i].y(),
        cz + radius * v[i].z();
  }
  mesh.F.resize(Eigen::Index(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) mesh.F.row(Eigen::Index(i)) = f[i].transpose();
  return mesh;
}

filter::Mesh make_cube(double h) {
  filter::Mesh mesh;
  mesh.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    mesh.V.row(i) << ((i & 1) ? h : -h), ((i & 2) ? h : -h), ((i & 4) ? h : -h);
  }
  // Two triangles per face, counter-clockwise seen from outside.
  mesh.F.resize(12, 3);
  mesh.F << 0, 2, 3, 0, 3, 1,  // z = -h
      4, 5, 7, 4, 7, 6,        // z = +h
      0, 1, 5, 0, 5, 4,        // y = -h
      2, 6, 7, 2, 7, 3,        // y = +h
      0, 4, 6, 0, 6, 2,        // x = -h
      1, 3, 7, 1, 7, 5;        // x = +h
  return mesh;
}

filter::Mesh make_torus(double R, double r, int n_u, int n_v) {
  filter::Mesh mesh;
  mesh.V.resize(Eigen::Index(n_u) * n_v, 3);
  mesh.F.resize(Eigen::Index(n_u) * n_v * 2, 3);
  const double two_pi = 2.0 * std::numbers::pi;
  for (int i = 0; i < n_u; ++i) {
    for (int j = 0; j < n_v; ++j) {
      const double u = two_pi * i / n_u, v = two_pi * j / n_v;
      mesh.V.row(Eigen::Index(i) * n_v + j) << (R + r * std::cos(v)) * std::cos(u),
          (R + r * std::cos(v)) * std::sin(u), r * std::sin(v);
    }
  }
  Eigen::Index k = 0;
  for (int i = 0; i < n_u; ++i) {
    for (int j = 0; j < n_v; ++j) {
      const int a = i * n_v + j, b = ((i + 1) % n_u) * n_v + j,
                c = ((i + 1) % n_u) * n_v + (j + 1) % n_v, d = i * n_v + (j + 1) % n_v;
      // du x dv points outwards for this parametrisation.
      mesh.F.row(k++) << a, b, c;
      mesh.F.row(k++) << a, c, d;
    }
  }
  return mesh;
}

}  // namespace persuade::testing
