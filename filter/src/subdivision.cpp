#include "persuade/filter/subdivision.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/SparseCore>

#include "persuade/core/error.hpp"

namespace persuade::filter {
namespace {

struct EdgeCorner {
  std::uint64_t key;  // (min << 32) | max
  int opposite;       // the face's third corner
  std::int64_t face;
  int slot;  // which edge of the face (0: 01, 1: 12, 2: 20)
};

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b));
  const auto hi = static_cast<std::uint32_t>(std::max(a, b));
  return (std::uint64_t{lo} << 32) | hi;
}

}  // namespace

Mesh subdivide(const Mesh& mesh, SubdivisionScheme scheme) {
  const Eigen::Index nv = mesh.vertex_count();
  const Eigen::Index nf = mesh.face_count();
  std::vector<EdgeCorner> corners;
  corners.reserve(static_cast<std::size_t>(nf) * 3);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      corners.push_back(
          {edge_key(mesh.F(f, k), mesh.F(f, (k + 1) % 3)), mesh.F(f, (k + 2) % 3), f, k});
  std::sort(corners.begin(), corners.end(),
            [](const EdgeCorner& a, const EdgeCorner& b) { return a.key < b.key; });

  std::vector<Eigen::Triplet<double>> weights;
  weights.reserve(static_cast<std::size_t>(nv) * 8 + corners.size() * 2);
  Faces edge_vertex(nf, 3);  // new vertex index of each face edge
  Eigen::Index next = nv;
  // Loop's even-vertex rule needs each old vertex's neighbours and whether
  // it lies on a boundary or non-manifold edge.
  std::vector<std::vector<int>> ring(
      scheme == SubdivisionScheme::loop ? static_cast<std::size_t>(nv) : 0);
  std::vector<std::vector<int>> boundary_ring(ring.size());
  std::vector<char> pinned(ring.size(), 0);
  for (std::size_t i = 0; i < corners.size();) {
    std::size_t j = i;
    while (j < corners.size() && corners[j].key == corners[i].key) ++j;
    const int a = static_cast<int>(corners[i].key >> 32);
    const int b = static_cast<int>(corners[i].key & 0xffffffffu);
    const Eigen::Index e = next++;
    for (std::size_t c = i; c < j; ++c)
      edge_vertex(corners[c].face, corners[c].slot) = static_cast<int>(e);
    const std::size_t faces_on_edge = j - i;
    if (scheme == SubdivisionScheme::loop && faces_on_edge == 2) {
      weights.emplace_back(e, a, 3.0 / 8.0);
      weights.emplace_back(e, b, 3.0 / 8.0);
      weights.emplace_back(e, corners[i].opposite, 1.0 / 8.0);
      weights.emplace_back(e, corners[i + 1].opposite, 1.0 / 8.0);
    } else {
      weights.emplace_back(e, a, 0.5);
      weights.emplace_back(e, b, 0.5);
    }
    if (scheme == SubdivisionScheme::loop) {
      ring[static_cast<std::size_t>(a)].push_back(b);
      ring[static_cast<std::size_t>(b)].push_back(a);
      if (faces_on_edge == 1) {
        boundary_ring[static_cast<std::size_t>(a)].push_back(b);
        boundary_ring[static_cast<std::size_t>(b)].push_back(a);
      } else if (faces_on_edge > 2) {
        pinned[static_cast<std::size_t>(a)] = pinned[static_cast<std::size_t>(b)] = 1;
      }
    }
    i = j;
  }
  for (Eigen::Index v = 0; v < nv; ++v) {
    const auto sv = static_cast<std::size_t>(v);
    if (scheme == SubdivisionScheme::midpoint || ring[sv].empty() || pinned[sv]) {
      weights.emplace_back(v, v, 1.0);
    } else if (!boundary_ring[sv].empty()) {
      if (boundary_ring[sv].size() != 2) {
        weights.emplace_back(v, v, 1.0);
        continue;
      }
      weights.emplace_back(v, v, 0.75);
      weights.emplace_back(v, boundary_ring[sv][0], 0.125);
      weights.emplace_back(v, boundary_ring[sv][1], 0.125);
    } else {
      const double n = static_cast<double>(ring[sv].size());
      const double inner = 3.0 / 8.0 + 0.25 * std::cos(2.0 * std::numbers::pi / n);
      const double beta = (5.0 / 8.0 - inner * inner) / n;
      weights.emplace_back(v, v, 1.0 - n * beta);
      for (const int u : ring[sv]) weights.emplace_back(v, u, beta);
    }
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> S(next, nv);
  S.setFromTriplets(weights.begin(), weights.end());

  Mesh out;
  out.V = S * mesh.V;
  out.F.resize(4 * nf, 3);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), c = mesh.F(f, 2);
    const int ab = edge_vertex(f, 0), bc = edge_vertex(f, 1), ca = edge_vertex(f, 2);
    out.F.row(4 * f + 0) << a, ab, ca;
    out.F.row(4 * f + 1) << ab, b, bc;
    out.F.row(4 * f + 2) << ca, bc, c;
    out.F.row(4 * f + 3) << ab, bc, ca;
  }
  for (const auto& [name, values] : mesh.vertex_attributes)
    out.vertex_attributes[name] = S * values;
  return out;
}

Mesh subdivide_to(const Mesh& mesh, std::int64_t target_vertices, SubdivisionScheme scheme,
                  int* steps) {
  constexpr std::int64_t kMaxVertices = 50'000'000;
  if (target_vertices > kMaxVertices)
    throw InputError("cannot subdivide to " + std::to_string(target_vertices) +
                     " vertices (at most " + std::to_string(kMaxVertices) + ")");
  Mesh current = mesh;
  int done = 0;
  while (current.vertex_count() < target_vertices) {
    current = subdivide(current, scheme);
    ++done;
  }
  if (steps) *steps = done;
  return current;
}

}  // namespace persuade::filter
