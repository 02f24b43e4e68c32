// OFF (Object File Format, ascii): reading and writing.
#include "mesh_formats.hpp"

#include "persuade/core/error.hpp"

namespace persuade::filter::detail {
namespace {

/// The next line with content, comments ('#' to the end) removed.
bool next_content_line(Lines& lines, std::string_view& line) {
  while (lines.next(line)) {
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    Tokens probe(line);
    if (probe.next()) return true;
  }
  return false;
}

}  // namespace

Mesh read_off(std::string_view text, const std::string& source, MeshReadReport* report) {
  Lines lines(text);
  std::string_view line;
  if (!next_content_line(lines, line)) fail(source, std::nullopt, "the file is empty");
  Tokens header(line);
  const std::string_view magic = *header.next();
  const bool valid_magic =
      magic.size() >= 3 && magic.substr(magic.size() - 3) == "OFF" &&
      magic.substr(0, magic.size() - 3).find_first_not_of("STCN") == std::string_view::npos;
  if (!valid_magic) {
    fail(source, lines.number(),
         "not an OFF file (first word " + quoted(magic) + ", expected OFF, COFF, NOFF or STOFF)");
  }
  auto counts_token = header.next();
  if (counts_token && *counts_token == "BINARY")
    fail(source, lines.number(), "binary OFF is not supported");
  Tokens counts_line = header;
  if (!counts_token) {
    if (!next_content_line(lines, line)) fail(source, lines.number(), "missing vertex count");
    counts_line = Tokens(line);
    counts_token = counts_line.next();
  }
  const std::int64_t nv = parse_count(counts_token, source, lines.number(), "vertex count");
  const std::int64_t nf = parse_count(counts_line.next(), source, lines.number(), "face count");

  MeshBuilder builder;
  builder.xyz.reserve(plausible_count(nv, text.size(), 6) * 3);  // "0 0 0\n" per vertex
  for (std::int64_t i = 0; i < nv; ++i) {
    if (!next_content_line(lines, line))
      fail(source, lines.number(),
           "the file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
    Tokens tokens(line);
    add_text_vertex(tokens, builder, source, lines.number());
  }
  std::vector<std::int64_t> polygon;
  for (std::int64_t f = 0; f < nf; ++f) {
    if (!next_content_line(lines, line))
      fail(source, lines.number(),
           "the file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    Tokens tokens(line);
    const std::int64_t k = parse_count(tokens.next(), source, lines.number(), "face corner count");
    if (k < 3) fail(source, lines.number(), "face has fewer than 3 corners");
    polygon.clear();
    for (std::int64_t j = 0; j < k; ++j) {
      const auto token = tokens.next();
      if (!token)
        fail(source, lines.number(),
             "face lists " + std::to_string(j) + " of " + std::to_string(k) + " corners");
      const auto index = parse_integer(*token);
      if (!index) fail(source, lines.number(), "malformed face index " + quoted(*token));
      polygon.push_back(*index);
    }
    builder.add_polygon(polygon, lines.number());
  }
  Mesh mesh = builder.finish(source);
  if (report) *report = builder.report;
  return mesh;
}

std::string off_bytes(const Mesh& mesh) {
  std::string out = "OFF\n";
  append_number(out, static_cast<std::int64_t>(mesh.vertex_count()));
  out += ' ';
  append_number(out, static_cast<std::int64_t>(mesh.face_count()));
  out += " 0\n";
  append_vertex_lines(out, mesh, "");
  append_face_lines(out, mesh, "3", 0);
  return out;
}

}  // namespace persuade::filter::detail
