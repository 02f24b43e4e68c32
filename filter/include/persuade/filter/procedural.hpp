#pragma once
// Meshes the project can always generate (no downloads). Every generator is
// deterministic: the same parameters give bit-identical meshes on every run.
//
// Thread safety: pure functions.
#include <cstdint>

#include "persuade/filter/mesh.hpp"

namespace persuade::filter {

/// A sphere of radius `radius` centred at the origin: the icosahedron,
/// `subdivisions` times midpoint-subdivided and projected onto the sphere.
/// 10 * 4^subdivisions + 2 vertices, outward normals.
Mesh icosphere(int subdivisions, double radius = 1.0);

/// The flat square [0, size]^2 in the plane z = 0, an n by n grid of
/// vertices (n >= 2), each cell split into two triangles, normals +z.
Mesh grid_plane(int n, double size = 1.0);

}  // namespace persuade::filter
