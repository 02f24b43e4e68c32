// Fuzz targets: the mesh readers of filter/mesh_io.hpp, as `persuade mesh`,
// `persuade filter` and the protocol's mesh files use them
// (read_mesh_from_memory is what read_mesh runs on the file's bytes). Built
// four times, PERSUADE_FUZZ_MESH_FORMAT selecting PLY, OBJ, OFF or STL.
//
// Invariants (mesh_io.hpp): a mesh read has vertices and faces, finite
// coordinates, face indices in range and no face repeating a corner, one
// attribute value per vertex. Round trips:
//   read -> write PLY (binary, double) -> read gives the same mesh, bit for bit;
//   read -> write in the input's own format -> read gives the same mesh (for
//   STL, which stores float triangles, from the second generation on: the
//   first write rounds to float and may merge corners that become equal;
//   coordinates beyond the float range must be refused by the STL writer).
#include <cmath>
#include <limits>

#include "fuzz_support.hpp"
#include "persuade/filter/mesh_io.hpp"

using namespace persuade;
using namespace persuade::filter;

#ifndef PERSUADE_FUZZ_MESH_FORMAT
#error "define PERSUADE_FUZZ_MESH_FORMAT as ply, obj, off or stl"
#endif
#define PERSUADE_STRINGIFY2(x) #x
#define PERSUADE_STRINGIFY(x) PERSUADE_STRINGIFY2(x)

namespace {

void check_mesh(const Mesh& m) {
  PERSUADE_FUZZ_CHECK(m.vertex_count() > 0 && m.face_count() > 0);
  for (Eigen::Index i = 0; i < m.V.size(); ++i) PERSUADE_FUZZ_CHECK(std::isfinite(m.V.data()[i]));
  for (Eigen::Index f = 0; f < m.face_count(); ++f) {
    for (int c = 0; c < 3; ++c) PERSUADE_FUZZ_CHECK(m.F(f, c) >= 0 && m.F(f, c) < m.vertex_count());
    PERSUADE_FUZZ_CHECK(m.F(f, 0) != m.F(f, 1) && m.F(f, 1) != m.F(f, 2) && m.F(f, 0) != m.F(f, 2));
  }
  for (const auto& [name, values] : m.vertex_attributes) {
    PERSUADE_FUZZ_CHECK(!name.empty());
    PERSUADE_FUZZ_CHECK(values.size() == m.vertex_count());
  }
}

bool same_mesh(const Mesh& a, const Mesh& b, bool with_attributes) {
  if (a.V.rows() != b.V.rows() || a.F.rows() != b.F.rows()) return false;
  for (Eigen::Index i = 0; i < a.V.size(); ++i)
    if (!fuzz::same_bits(a.V.data()[i], b.V.data()[i])) return false;
  if (a.F != b.F) return false;
  if (!with_attributes) return true;
  if (a.vertex_attributes.size() != b.vertex_attributes.size()) return false;
  for (const auto& [name, values] : a.vertex_attributes) {
    const auto other = b.vertex_attributes.find(name);
    if (other == b.vertex_attributes.end() || other->second.size() != values.size()) return false;
    for (Eigen::Index i = 0; i < values.size(); ++i)
      if (!fuzz::same_bits(values[i], other->second[i])) return false;
  }
  return true;
}

bool fits_float(const Mesh& m) {
  return (m.V.array().abs() <= double(std::numeric_limits<float>::max())).all();
}

// Whether some face has two corners at the same 32-bit float point (STL
// would join them and lose the face; its writer refuses such meshes).
bool face_collapses_in_float(const Mesh& m) {
  for (Eigen::Index f = 0; f < m.face_count(); ++f) {
    float p[3][3];
    for (int k = 0; k < 3; ++k)
      for (int axis = 0; axis < 3; ++axis) p[k][axis] = static_cast<float>(m.V(m.F(f, k), axis));
    const auto same = [&](int a, int b) {
      return p[a][0] == p[b][0] && p[a][1] == p[b][1] && p[a][2] == p[b][2];
    };
    if (same(0, 1) || same(1, 2) || same(0, 2)) return true;
  }
  return false;
}

Mesh read_back(const std::string& bytes, MeshFormat format, const char* what) {
  try {
    Mesh m = read_mesh_from_memory(bytes, format, what);
    check_mesh(m);
    return m;
  } catch (const Error& e) {
    std::fprintf(stderr, "the writer's output does not read back: %s\n", e.what());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const MeshFormat format = MeshFormat::PERSUADE_FUZZ_MESH_FORMAT;
  const std::string source_name = "fuzz." PERSUADE_STRINGIFY(PERSUADE_FUZZ_MESH_FORMAT);
  Mesh mesh;
  try {
    mesh = read_mesh_from_memory(std::string(fuzz::as_text(data, size)), format, source_name);
  } catch (const Error& e) {
    fuzz::check_error_names_source(e, source_name);
    return 0;
  }
  check_mesh(mesh);

  const Mesh via_ply = read_back(mesh_to_bytes(mesh, MeshFormat::ply), MeshFormat::ply, "ply");
  PERSUADE_FUZZ_CHECK(same_mesh(mesh, via_ply, true));

  if (format == MeshFormat::ply) {
    MeshWriteOptions ascii;
    ascii.ply_binary = false;
    const Mesh via_ascii =
        read_back(mesh_to_bytes(mesh, MeshFormat::ply, ascii), MeshFormat::ply, "ascii ply");
    PERSUADE_FUZZ_CHECK(same_mesh(mesh, via_ascii, true));
  } else if (format == MeshFormat::stl && (!fits_float(mesh) || face_collapses_in_float(mesh))) {
    // An ascii STL may hold doubles beyond the float range, or corners that
    // differ only below float precision; the binary STL writer refuses them
    // (instead of writing infinities or faces that cannot be read back).
    try {
      (void)mesh_to_bytes(mesh, format);
      fuzz::fail("the STL writer accepted a mesh binary STL cannot hold", __FILE__, __LINE__);
    } catch (const InputError&) {
    }
  } else if (format == MeshFormat::stl) {
    const Mesh second = read_back(mesh_to_bytes(mesh, format), format, "stl");
    const Mesh third = read_back(mesh_to_bytes(second, format), format, "stl again");
    PERSUADE_FUZZ_CHECK(same_mesh(second, third, false));
  } else {
    const Mesh same_format = read_back(mesh_to_bytes(mesh, format), format, source_name.c_str());
    PERSUADE_FUZZ_CHECK(same_mesh(mesh, same_format, false));
  }
  return 0;
}
