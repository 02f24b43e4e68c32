#pragma once
// Turning a protocol's MeshSource into a mesh: read the file or run the
// procedural generator.
#include "persuade/filter/mesh.hpp"
#include "persuade/protocols/protocol.hpp"

namespace persuade::protocols {

/// Reads `source.file` (resolved against the protocol's folder) or runs the
/// named generator with its options. Throws InputError for unreadable
/// files and unknown generators or options.
filter::Mesh load_mesh_source(const Protocol& protocol, const MeshSource& source);

/// The text that identifies the mesh for caching: the generator and its
/// options, or the file's path and SHA-256.
std::string mesh_identity(const Protocol& protocol, const MeshSource& source);

}  // namespace persuade::protocols
