#include "persuade/filter/procedural.hpp"

#include <cmath>
#include <stdexcept>

#include "persuade/filter/subdivision.hpp"

namespace persuade::filter {

Mesh icosphere(int subdivisions, double radius) {
  if (subdivisions < 0 || subdivisions > 10)
    throw std::invalid_argument("icosphere: subdivisions must be in [0, 10]");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  Mesh mesh;
  mesh.V.resize(12, 3);
  mesh.V << -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0,  //
      0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t,        //
      t, 0, -1, t, 0, 1, -t, 0, -1, -t, 0, 1;
  mesh.F.resize(20, 3);
  mesh.F << 0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11,  //
      1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,        //
      3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9,            //
      4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1;
  for (int s = 0; s < subdivisions; ++s) mesh = subdivide(mesh, SubdivisionScheme::midpoint);
  mesh.V.rowwise().normalize();
  mesh.V *= radius;
  return mesh;
}

Mesh grid_plane(int n, double size) {
  if (n < 2) throw std::invalid_argument("grid_plane: n must be at least 2");
  Mesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(n) * n, 3);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      mesh.V.row(j * n + i) << size * i / (n - 1), size * j / (n - 1), 0.0;
  mesh.F.resize(2 * static_cast<Eigen::Index>(n - 1) * (n - 1), 3);
  Eigen::Index f = 0;
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      mesh.F.row(f++) << a, b, d;
      mesh.F.row(f++) << a, d, c;
    }
  }
  return mesh;
}

}  // namespace persuade::filter
