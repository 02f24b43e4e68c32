// Mesh file dispatch: the format from the extension, the reader or writer for it,
// validation of what was read, and the file access.
#include "persuade/filter/mesh_io.hpp"

#include <algorithm>
#include <cctype>

#include "mesh_formats.hpp"
#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/filter/mesh_check.hpp"

namespace persuade::filter {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

MeshFormat mesh_format_from_path(const std::filesystem::path& path) {
  const std::string extension = lower(path.extension().string());
  if (extension == ".ply") return MeshFormat::ply;
  if (extension == ".obj") return MeshFormat::obj;
  if (extension == ".off") return MeshFormat::off;
  if (extension == ".stl") return MeshFormat::stl;
  detail::fail(path.string(), std::nullopt,
               "unknown mesh format '" + path.extension().string() +
                   "' (expected .ply, .obj, .off or .stl)");
}

Mesh read_mesh_from_memory(const std::string& bytes, MeshFormat format,
                           const std::string& source_name, MeshReadReport* report) {
  MeshReadReport local;
  MeshReadReport* sink = report ? report : &local;
  if (bytes.empty()) detail::fail(source_name, std::nullopt, "the file is empty");
  Mesh mesh;
  switch (format) {
    case MeshFormat::ply:
      mesh = detail::read_ply(bytes, source_name, sink);
      break;
    case MeshFormat::obj:
      mesh = detail::read_obj(bytes, source_name, sink);
      break;
    case MeshFormat::off:
      mesh = detail::read_off(bytes, source_name, sink);
      break;
    case MeshFormat::stl:
      mesh = detail::read_stl(bytes, source_name, sink);
      break;
  }
  sink->format = format;
  validate_mesh(mesh, source_name);
  return mesh;
}

Mesh read_mesh(const std::filesystem::path& path, MeshReadReport* report) {
  const MeshFormat format = mesh_format_from_path(path);
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    detail::fail(path.string(), std::nullopt, "is a directory, not a mesh file");
  return read_mesh_from_memory(persuade::read_file(path), format, path.string(), report);
}

std::string mesh_to_bytes(const Mesh& mesh, MeshFormat format, const MeshWriteOptions& options) {
  switch (format) {
    case MeshFormat::ply:
      return detail::ply_bytes(mesh, options);
    case MeshFormat::obj:
      return detail::obj_bytes(mesh);
    case MeshFormat::off:
      return detail::off_bytes(mesh);
    case MeshFormat::stl:
      return detail::stl_bytes(mesh);
  }
  return {};
}

void write_mesh(const std::filesystem::path& path, const Mesh& mesh,
                const MeshWriteOptions& options) {
  const MeshFormat format = mesh_format_from_path(path);
  std::string bytes;
  try {
    bytes = mesh_to_bytes(mesh, format, options);
  } catch (const InputError& e) {
    if (!e.location().file.empty()) throw;
    throw InputError(SourceLocation{path.string(), {}, {}}, e.message());  // name the output
  }
  write_file_atomically(path, bytes);
}

}  // namespace persuade::filter
