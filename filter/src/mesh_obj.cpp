// Wavefront OBJ: reading (v and f statements) and writing.
#include "mesh_formats.hpp"

#include "persuade/core/error.hpp"

namespace persuade::filter::detail {

Mesh read_obj(std::string_view text, const std::string& source, MeshReadReport* report) {
  MeshBuilder builder;
  builder.file_index_base = 1;
  Lines lines(text);
  std::string_view line;
  std::vector<std::int64_t> polygon;
  while (lines.next(line)) {
    Tokens tokens(line);
    const auto keyword = tokens.next();
    if (!keyword || keyword->front() == '#') continue;
    if (*keyword == "v") {
      add_text_vertex(tokens, builder, source, lines.number());
    } else if (*keyword == "f") {
      polygon.clear();
      while (const auto token = tokens.next()) {
        // "a", "a/t", "a/t/n" or "a//n": the vertex index is the first field.
        const std::string_view field = token->substr(0, token->find('/'));
        const auto index = parse_integer(field);
        if (!index || *index == 0)
          fail(source, lines.number(), "malformed face index " + quoted(*token));
        // Negative indices count back from the latest vertex.
        polygon.push_back(*index > 0 ? *index - 1 : builder.vertex_count() + *index);
      }
      if (polygon.size() < 3) fail(source, lines.number(), "face has fewer than 3 corners");
      builder.add_polygon(polygon, lines.number());
    }
    // Other statements (vt, vn, g, o, s, usemtl, mtllib, l, ...) carry no
    // geometry we use.
  }
  Mesh mesh = builder.finish(source);
  if (report) *report = builder.report;
  return mesh;
}

std::string obj_bytes(const Mesh& mesh) {
  std::string out = "# written by persuade\n";
  append_vertex_lines(out, mesh, "v");
  append_face_lines(out, mesh, "f", 1);
  return out;
}

}  // namespace persuade::filter::detail
