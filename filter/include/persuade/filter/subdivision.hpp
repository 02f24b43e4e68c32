#pragma once
// 1-to-4 triangle subdivision: midpoint (positions on the old surface, so
// the geometry is unchanged) and Loop (Loop 1987; smooth limit surface).
//
// Vertex identity: the old vertices keep their indices 0..#V-1; the new edge
// vertices follow, one per unique edge in ascending (min, max) index order.
// Vertex attributes are carried through with the same weights as positions.
// Loop masks: interior edge 3/8, 3/8, 1/8, 1/8; boundary or non-manifold
// edge 1/2, 1/2; interior old vertex Loop's beta; boundary old vertex
// 3/4 and 1/8, 1/8 of its two boundary neighbours; a vertex on a
// non-manifold edge, or with other than two boundary neighbours, keeps its
// position.
//
// Thread safety: pure functions.
#include <cstdint>

#include "persuade/filter/mesh.hpp"

namespace persuade::filter {

enum class SubdivisionScheme { midpoint, loop };

/// One 1-to-4 step: #F' = 4 #F, #V' = #V + #edges.
Mesh subdivide(const Mesh& mesh, SubdivisionScheme scheme = SubdivisionScheme::loop);

/// Repeats subdivide() until the mesh has at least `target_vertices`
/// vertices (no step when it has them already). Throws InputError when
/// target_vertices exceeds 50 million (int indices and memory).
Mesh subdivide_to(const Mesh& mesh, std::int64_t target_vertices,
                  SubdivisionScheme scheme = SubdivisionScheme::loop, int* steps = nullptr);

}  // namespace persuade::filter
