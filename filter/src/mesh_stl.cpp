// STL (binary and ascii): reading, merging shared corners, and writing binary.
#include "mesh_formats.hpp"

#include <Eigen/Geometry>
#include <unordered_map>

#include "persuade/core/error.hpp"

namespace persuade::filter::detail {
namespace {

struct CornerKey {
  std::uint64_t x, y, z;
  bool operator==(const CornerKey&) const = default;
};
struct CornerHash {
  std::size_t operator()(const CornerKey& k) const {
    std::uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h ^= k.y + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    h ^= k.z + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

/// Merges bit-identical STL corners into shared vertices.
class StlCorners {
 public:
  StlCorners(MeshBuilder& builder, const std::string& source)
      : builder_(builder), source_(source) {}
  std::int64_t add(double x, double y, double z, std::optional<std::int64_t> line) {
    const CornerKey key{std::bit_cast<std::uint64_t>(x + 0.0),
                        std::bit_cast<std::uint64_t>(y + 0.0),
                        std::bit_cast<std::uint64_t>(z + 0.0)};  // + 0.0 folds -0 into 0
    const auto [it, inserted] = index_.try_emplace(key, builder_.vertex_count());
    if (inserted)
      builder_.add_vertex(x, y, z, source_, line);
    else
      ++builder_.report.stl_corners_merged;
    return it->second;
  }

 private:
  MeshBuilder& builder_;
  const std::string& source_;
  std::unordered_map<CornerKey, std::int64_t, CornerHash> index_;
};

// STL stores each face's corners, not shared vertices, and readers (this
// one too) join corners at the same point. A face two of whose corners
// round to the same 32-bit floats would come back with a repeated corner
// and be dropped, so it is refused here instead of lost there.
void check_faces_survive_float(const Mesh& mesh) {
  for (Eigen::Index f = 0; f < mesh.face_count(); ++f) {
    std::array<std::array<float, 3>, 3> corner{};
    for (int k = 0; k < 3; ++k)
      for (int axis = 0; axis < 3; ++axis)
        corner[k][axis] = static_cast<float>(mesh.V(mesh.F(f, k), axis));
    if (corner[0] == corner[1] || corner[1] == corner[2] || corner[0] == corner[2])
      throw InputError("face " + std::to_string(f) +
                       " has two corners at the same point in STL's 32-bit floats, so STL "
                       "would lose it (write PLY or OBJ instead)");
  }
}

}  // namespace

Mesh read_stl(std::string_view bytes, const std::string& source, MeshReadReport* report) {
  MeshBuilder builder;
  StlCorners corners(builder, source);
  bool binary = false;
  std::uint32_t triangle_count = 0;
  if (bytes.size() >= 84) {
    std::memcpy(&triangle_count, bytes.data() + 80, 4);
    if constexpr (std::endian::native == std::endian::big)
      triangle_count = __builtin_bswap32(triangle_count);
    binary = 84 + 50 * static_cast<std::uint64_t>(triangle_count) == bytes.size();
  }
  if (binary) {
    for (std::uint32_t t = 0; t < triangle_count; ++t) {
      const char* record = bytes.data() + 84 + 50 * static_cast<std::size_t>(t) + 12;
      std::int64_t index[3];
      for (int k = 0; k < 3; ++k) {
        float c[3];
        std::memcpy(c, record + 12 * k, 12);
        index[k] = corners.add(c[0], c[1], c[2], std::nullopt);
      }
      builder.add_triangle(index[0], index[1], index[2], std::nullopt);
    }
  } else {
    Lines lines(bytes);
    std::string_view line;
    if (!lines.next(line) || Tokens(line).next() != "solid")
      fail(source, 1, "not an STL file (neither binary nor starting with 'solid')");
    std::vector<std::int64_t> facet;
    while (lines.next(line)) {
      Tokens tokens(line);
      const auto keyword = tokens.next();
      if (keyword == "vertex") {
        double c[3];
        for (double& value : c) {
          const auto token = tokens.next();
          const auto parsed = token ? parse_real(*token) : std::nullopt;
          if (!parsed) fail(source, lines.number(), "malformed STL vertex");
          value = *parsed;
        }
        facet.push_back(corners.add(c[0], c[1], c[2], lines.number()));
      } else if (keyword == "endloop") {
        if (facet.size() != 3) fail(source, lines.number(), "STL facet does not have 3 vertices");
        builder.add_triangle(facet[0], facet[1], facet[2], lines.number());
        facet.clear();
      }
    }
  }
  Mesh mesh = builder.finish(source);
  if (report) *report = builder.report;
  return mesh;
}

std::string stl_bytes(const Mesh& mesh) {
  check_positions_fit_float(mesh, "STL");
  check_faces_survive_float(mesh);
  std::string out(80, '\0');
  const std::string title = "binary STL written by persuade";
  std::copy(title.begin(), title.end(), out.begin());
  append_binary(out, static_cast<std::uint32_t>(mesh.face_count()));
  for (Eigen::Index f = 0; f < mesh.face_count(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0));
    const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1));
    const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    for (int axis = 0; axis < 3; ++axis) append_binary(out, static_cast<float>(n[axis]));
    for (const Eigen::Vector3d* p : {&a, &b, &c})
      for (int axis = 0; axis < 3; ++axis) append_binary(out, static_cast<float>((*p)[axis]));
    append_binary(out, std::uint16_t{0});
  }
  return out;
}

}  // namespace persuade::filter::detail
