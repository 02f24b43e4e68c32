#pragma once
// Reading and writing triangle meshes: PLY (ascii and binary, faces and
// triangle strips), OBJ, OFF and STL.
//
// Vertex identity is preserved: the i-th vertex of the file is row i of V,
// nothing is merged, reordered or dropped (except STL, which stores no shared
// vertices; there, bit-identical corner positions are merged in order of first
// appearance). Polygons with more than three corners are split into a fan
// (0,1,2), (0,2,3), ... around their first corner. Faces whose corners repeat
// an index (e.g. the swap triangles of a strip) are dropped and counted.
//
// Errors: every failure throws persuade::InputError whose location names the
// file, and the line for text formats ("mesh.obj:12: face index 900 out of
// range (the file has 800 vertices)"). A mesh with no vertices or no faces,
// a non-finite coordinate or an out-of-range index is an error. Zero-area
// faces, isolated vertices and non-manifold edges are accepted as they are
// (see mesh_check.hpp for how they are counted and how curvature treats
// them).
//
// Thread safety: the functions share no state; call them from any thread.
#include <cstdint>
#include <filesystem>
#include <string>

#include "persuade/filter/mesh.hpp"

namespace persuade::filter {

enum class MeshFormat { ply, obj, off, stl };

/// The format named by a path's extension (case-insensitive: .ply, .obj,
/// .off, .stl). Throws InputError "<path>: unknown mesh format '.xyz'
/// (expected .ply, .obj, .off or .stl)".
MeshFormat mesh_format_from_path(const std::filesystem::path& path);

/// What a reader did besides filling the mesh.
struct MeshReadReport {
  MeshFormat format = MeshFormat::ply;
  /// Faces (or strip triangles) dropped because two corners share an index.
  std::int64_t repeated_index_faces_dropped = 0;
  /// Polygons with more than three corners that were split into fans.
  std::int64_t polygons_triangulated = 0;
  /// STL only: corner positions merged into shared vertices.
  std::int64_t stl_corners_merged = 0;
};

/// Reads the mesh at `path`, the format chosen by the extension. PLY vertex
/// properties other than x, y, z that are scalars (e.g. "saliency", "nx",
/// "red") become Mesh::vertex_attributes (as double). Throws InputError.
Mesh read_mesh(const std::filesystem::path& path, MeshReadReport* report = nullptr);

/// Parses a mesh held in memory; `source_name` is used in error messages.
Mesh read_mesh_from_memory(const std::string& bytes, MeshFormat format,
                           const std::string& source_name, MeshReadReport* report = nullptr);

struct MeshWriteOptions {
  /// PLY only: binary little-endian (default) or ascii.
  bool ply_binary = true;
  /// PLY only: write positions and attributes as 32-bit float instead of
  /// 64-bit double (double round-trips exactly).
  bool ply_single_precision = false;
};

/// Writes `mesh` to `path` (format by extension) atomically: on failure no
/// file is left behind. PLY stores every vertex attribute as a vertex
/// property of the same name (names must be non-empty and free of
/// whitespace); OBJ/OFF/STL carry positions and faces only (STL as binary
/// float triangles, which loses vertex sharing). Throws InputError (naming
/// `path`) for an unknown extension, an invalid attribute or, for STL and
/// single-precision PLY, a coordinate beyond the 32-bit float range;
/// RunError when the file cannot be written.
void write_mesh(const std::filesystem::path& path, const Mesh& mesh,
                const MeshWriteOptions& options = {});

/// The bytes write_mesh would write.
std::string mesh_to_bytes(const Mesh& mesh, MeshFormat format,
                          const MeshWriteOptions& options = {});

}  // namespace persuade::filter
