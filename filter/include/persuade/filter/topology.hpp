#pragma once
// Vertex adjacency (1-rings) of a triangle mesh.
//
// Thread safety: pure functions; a built VertexAdjacency is immutable.
#include <cstdint>
#include <span>
#include <vector>

#include "persuade/filter/mesh.hpp"

namespace persuade::filter {

/// A list per vertex in compressed rows: list(v) is
/// indices[offsets[v], offsets[v + 1]).
template <class Offset>
struct PerVertexLists {
  std::vector<Offset> offsets;  ///< #V + 1
  std::vector<int> indices;

  std::span<const int> list(Eigen::Index v) const {
    const auto begin = offsets[static_cast<std::size_t>(v)];
    const auto end = offsets[static_cast<std::size_t>(v) + 1];
    return {indices.data() + begin, static_cast<std::size_t>(end - begin)};
  }
};

/// The 1-ring of every vertex: neighbors(v) lists each vertex sharing an
/// edge with v once, in ascending index order.
struct VertexAdjacency : PerVertexLists<std::int64_t> {
  std::span<const int> neighbors(Eigen::Index v) const { return list(v); }
};

///   F  #F by 3 indices into [0, vertex_count)
VertexAdjacency vertex_adjacency(const Faces& F, Eigen::Index vertex_count);

/// The faces around every vertex: faces(v) lists each face with v as a
/// corner, in ascending face order (a face twice if v is two of its corners).
struct VertexFaces : PerVertexLists<int> {
  std::span<const int> faces(Eigen::Index v) const { return list(v); }
};

///   F  #F by 3 indices into [0, vertex_count)
VertexFaces vertex_faces(const Faces& F, Eigen::Index vertex_count);

}  // namespace persuade::filter
