// The out-of-line building blocks of mesh_formats.hpp, shared by the format files.
#include "mesh_formats.hpp"

#include <cmath>

#include "persuade/core/error.hpp"

namespace persuade::filter::detail {

[[noreturn]] void fail(const std::string& source, std::optional<std::int64_t> line,
                       const std::string& message) {
  throw InputError(SourceLocation{source, line, std::nullopt}, message);
}

std::string quoted(std::string_view token) {
  constexpr std::size_t kMax = 40;
  std::string s(token.substr(0, kMax));
  if (token.size() > kMax) s += "...";
  return "'" + s + "'";
}

Mesh MeshBuilder::finish(const std::string& source) {
  Mesh mesh;
  const std::int64_t nv = vertex_count();
  if (nv == 0) fail(source, std::nullopt, "the mesh has no vertices");
  const auto nf = static_cast<std::int64_t>(corners.size() / 3);
  for (std::int64_t f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int index = corners[static_cast<std::size_t>(3 * f + k)];
      if (index < 0 || index >= nv) {
        std::optional<std::int64_t> line;
        if (static_cast<std::size_t>(f) < triangle_lines.size())
          line = triangle_lines[static_cast<std::size_t>(f)];
        const std::string quoted_index =
            index == std::numeric_limits<int>::max()
                ? std::string("too large")
                : std::to_string(std::int64_t{index} + file_index_base);
        // With a line the reader finds the face there; without one (binary
        // PLY) the face's position in the file says which.
        fail(source, line,
             (line ? std::string("vertex index ")
                   : "face " + std::to_string(f) + " has vertex index ") +
                 quoted_index + " out of range (the file has " + std::to_string(nv) + " vertices)");
      }
    }
  }
  if (nf == 0) fail(source, std::nullopt, "the mesh has no faces");
  mesh.V = Eigen::Map<const Vertices>(xyz.data(), nv, 3);
  mesh.F = Eigen::Map<const Faces>(corners.data(), nf, 3);
  return mesh;
}

void add_text_vertex(Tokens& tokens, MeshBuilder& builder, const std::string& source,
                     std::int64_t line) {
  double c[3];
  for (double& value : c) {
    const auto token = tokens.next();
    if (!token) fail(source, line, "vertex has fewer than 3 coordinates");
    const auto parsed = parse_real(*token);
    if (!parsed) fail(source, line, "malformed vertex coordinate " + quoted(*token));
    value = *parsed;
  }
  builder.add_vertex(c[0], c[1], c[2], source, line);
}

std::int64_t parse_count(std::optional<std::string_view> token, const std::string& source,
                         std::int64_t line, const char* what) {
  if (!token) fail(source, line, std::string("missing ") + what);
  const auto value = parse_integer(*token);
  if (!value || *value < 0)
    fail(source, line, std::string("malformed ") + what + " " + quoted(*token));
  return *value;
}

std::size_t plausible_count(std::int64_t count, std::size_t bytes_left, std::size_t min_bytes) {
  const auto most = static_cast<std::int64_t>(bytes_left / std::max<std::size_t>(min_bytes, 1));
  return static_cast<std::size_t>(std::min(count, most + 1));
}

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}
void append_number(std::string& out, std::int64_t value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

void check_positions_fit_float(const Mesh& mesh, const char* format) {
  for (Eigen::Index v = 0; v < mesh.vertex_count(); ++v)
    for (int axis = 0; axis < 3; ++axis)
      if (std::abs(mesh.V(v, axis)) > std::numeric_limits<float>::max())
        throw InputError("vertex " + std::to_string(v) + " has a coordinate beyond the range of " +
                         format + "'s 32-bit floats");
}

void append_face_lines(std::string& out, const Mesh& mesh, const char* prefix, int base) {
  for (Eigen::Index f = 0; f < mesh.face_count(); ++f) {
    out += prefix;
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_number(out, static_cast<std::int64_t>(mesh.F(f, k)) + base);
    }
    out += '\n';
  }
}

void append_vertex_lines(std::string& out, const Mesh& mesh, const char* prefix) {
  for (Eigen::Index v = 0; v < mesh.vertex_count(); ++v) {
    out += prefix;
    for (int axis = 0; axis < 3; ++axis) {
      if (axis > 0 || *prefix) out += ' ';
      append_number(out, mesh.V(v, axis));
    }
    out += '\n';
  }
}

}  // namespace persuade::filter::detail
