// Mesh readers and writers. Hand-written rather than OpenMesh's: OpenMesh 9
// builds a half-edge mesh, so it silently drops non-manifold faces, reads the
// `tristrips` element as zero faces while reporting success, and prints to
// stderr. An indexed reader keeps vertex identity and reports exact lines.
// (tests/filter_core compares these readers against OpenMesh where it works.)
#include "persuade/filter/mesh_io.hpp"

#include <fast_float/fast_float.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/filter/mesh_check.hpp"

namespace persuade::filter {
namespace {

// ---------------------------------------------------------------------------
// Shared building blocks

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

[[noreturn]] void fail(const std::string& source, std::optional<std::int64_t> line,
                       const std::string& message) {
  throw InputError(SourceLocation{source, line, std::nullopt}, message);
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/// Splits a line into whitespace-separated tokens, on demand.
class Tokens {
 public:
  explicit Tokens(std::string_view line) : rest_(line) {}
  std::optional<std::string_view> next() {
    std::size_t i = 0;
    while (i < rest_.size() && is_space(rest_[i])) ++i;
    if (i == rest_.size()) return std::nullopt;
    std::size_t j = i;
    while (j < rest_.size() && !is_space(rest_[j])) ++j;
    const std::string_view token = rest_.substr(i, j - i);
    rest_ = rest_.substr(j);
    return token;
  }

 private:
  std::string_view rest_;
};

/// Iterates the lines of a text, counting them (1-based).
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    pos_ = stop + 1;
    ++number_;
    return true;
  }
  std::int64_t number() const { return number_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::int64_t number_ = 0;
};

std::optional<double> parse_real(std::string_view token) {
  double value = 0;
  const char* begin = token.data();
  const char* end = begin + token.size();
  if (begin != end && *begin == '+') ++begin;  // fast_float rejects a leading '+'
  const auto result = fast_float::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

std::optional<std::int64_t> parse_integer(std::string_view token) {
  std::int64_t value = 0;
  const char* begin = token.data();
  const char* end = begin + token.size();
  if (begin != end && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

std::string quoted(std::string_view token) {
  constexpr std::size_t kMax = 40;
  std::string s(token.substr(0, kMax));
  if (token.size() > kMax) s += "...";
  return "'" + s + "'";
}

/// Collects vertices and triangles while reading, then checks and builds
/// the Mesh.
struct MeshBuilder {
  std::vector<double> xyz;
  std::vector<int> corners;                  // 3 per triangle
  std::vector<std::int64_t> triangle_lines;  // text formats: line of each triangle
  int file_index_base = 0;                   // 1 for OBJ: messages quote the file's index
  MeshReadReport report;

  std::int64_t vertex_count() const { return static_cast<std::int64_t>(xyz.size() / 3); }

  void add_vertex(double x, double y, double z, const std::string& source,
                  std::optional<std::int64_t> line) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      fail(source, line,
           "vertex " + std::to_string(vertex_count()) + " has a non-finite coordinate");
    }
    xyz.insert(xyz.end(), {x, y, z});
  }

  /// Adds a polygon (fan around its first corner), dropping triangles with a
  /// repeated index.
  void add_polygon(const std::vector<std::int64_t>& polygon, std::optional<std::int64_t> line) {
    if (polygon.size() > 3) ++report.polygons_triangulated;
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
      add_triangle(polygon[0], polygon[k], polygon[k + 1], line);
    }
  }

  void add_triangle(std::int64_t a, std::int64_t b, std::int64_t c,
                    std::optional<std::int64_t> line) {
    if (a == b || b == c || a == c) {
      ++report.repeated_index_faces_dropped;
      return;
    }
    // Indices are range-checked in finish(); clamp here only to fit an int.
    constexpr std::int64_t kBig = std::numeric_limits<int>::max();
    corners.insert(corners.end(), {static_cast<int>(std::clamp<std::int64_t>(a, -1, kBig)),
                                   static_cast<int>(std::clamp<std::int64_t>(b, -1, kBig)),
                                   static_cast<int>(std::clamp<std::int64_t>(c, -1, kBig))});
    if (line) triangle_lines.push_back(*line);
  }

  Mesh finish(const std::string& source) {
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
                   quoted_index + " out of range (the file has " + std::to_string(nv) +
                   " vertices)");
        }
      }
    }
    if (nf == 0) fail(source, std::nullopt, "the mesh has no faces");
    mesh.V = Eigen::Map<const Vertices>(xyz.data(), nv, 3);
    mesh.F = Eigen::Map<const Faces>(corners.data(), nf, 3);
    return mesh;
  }
};

/// Reads "x y z" (further numbers ignored) from a text line.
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

// ---------------------------------------------------------------------------
// OBJ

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

// ---------------------------------------------------------------------------
// OFF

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

std::int64_t parse_count(std::optional<std::string_view> token, const std::string& source,
                         std::int64_t line, const char* what) {
  if (!token) fail(source, line, std::string("missing ") + what);
  const auto value = parse_integer(*token);
  if (!value || *value < 0)
    fail(source, line, std::string("malformed ") + what + " " + quoted(*token));
  return *value;
}

/// How many of `count` items a header declares to reserve room for: never
/// more than the rest of the file could hold at `min_bytes` each, so a lying
/// header ("element vertex 9999999999") cannot make the reader allocate
/// gigabytes before it finds out the data is missing.
std::size_t plausible_count(std::int64_t count, std::size_t bytes_left, std::size_t min_bytes) {
  const auto most = static_cast<std::int64_t>(bytes_left / std::max<std::size_t>(min_bytes, 1));
  return static_cast<std::size_t>(std::min(count, most + 1));
}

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

// ---------------------------------------------------------------------------
// PLY

enum class PlyType { i8, u8, i16, u16, i32, u32, f32, f64 };

std::optional<PlyType> ply_type(std::string_view name) {
  if (name == "char" || name == "int8") return PlyType::i8;
  if (name == "uchar" || name == "uint8") return PlyType::u8;
  if (name == "short" || name == "int16") return PlyType::i16;
  if (name == "ushort" || name == "uint16") return PlyType::u16;
  if (name == "int" || name == "int32") return PlyType::i32;
  if (name == "uint" || name == "uint32") return PlyType::u32;
  if (name == "float" || name == "float32") return PlyType::f32;
  if (name == "double" || name == "float64") return PlyType::f64;
  return std::nullopt;
}

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::u8;
  PlyType value_type = PlyType::f32;
};

struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyEncoding { ascii, binary_little, binary_big };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::ascii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;
  std::int64_t data_line = 0;  // line number of the first data line (ascii)
};

PlyHeader parse_ply_header(std::string_view bytes, const std::string& source) {
  PlyHeader header;
  Lines lines(bytes);
  std::string_view line;
  if (!lines.next(line) || (line != "ply" && line != "ply\r"))
    fail(source, 1, "not a PLY file (it does not start with 'ply')");
  bool have_format = false;
  std::size_t offset = line.size() + 1;
  while (true) {
    if (!lines.next(line)) fail(source, lines.number(), "PLY header has no 'end_header'");
    offset += line.size() + 1;
    Tokens tokens(line);
    const auto keyword = tokens.next();
    if (!keyword || *keyword == "comment" || *keyword == "obj_info") continue;
    if (*keyword == "end_header") break;
    if (*keyword == "format") {
      const auto encoding = tokens.next();
      if (encoding == "ascii")
        header.encoding = PlyEncoding::ascii;
      else if (encoding == "binary_little_endian")
        header.encoding = PlyEncoding::binary_little;
      else if (encoding == "binary_big_endian")
        header.encoding = PlyEncoding::binary_big;
      else
        fail(source, lines.number(), "unknown PLY format " + quoted(encoding.value_or("")));
      have_format = true;
    } else if (*keyword == "element") {
      const auto name = tokens.next();
      if (!name) fail(source, lines.number(), "PLY element has no name");
      const std::int64_t count =
          parse_count(tokens.next(), source, lines.number(), "element count");
      header.elements.push_back(PlyElement{std::string(*name), count, {}});
    } else if (*keyword == "property") {
      if (header.elements.empty()) fail(source, lines.number(), "PLY property before any element");
      PlyProperty property;
      auto type_token = tokens.next();
      if (type_token == "list") {
        property.is_list = true;
        const auto count_type = tokens.next();
        const auto parsed = count_type ? ply_type(*count_type) : std::nullopt;
        if (!parsed || *parsed == PlyType::f32 || *parsed == PlyType::f64)
          fail(source, lines.number(),
               "bad PLY list count type " + quoted(count_type.value_or("")));
        property.count_type = *parsed;
        type_token = tokens.next();
      }
      const auto value_type = type_token ? ply_type(*type_token) : std::nullopt;
      if (!value_type)
        fail(source, lines.number(),
             "unknown PLY property type " + quoted(type_token.value_or("")));
      property.value_type = *value_type;
      const auto name = tokens.next();
      if (!name) fail(source, lines.number(), "PLY property has no name");
      // A name is a printable word; anything else (NUL, control bytes) would
      // become a vertex attribute no PLY writer can write back.
      if (std::any_of(name->begin(), name->end(), [](unsigned char c) { return !std::isprint(c); }))
        fail(source, lines.number(), "PLY property name has a non-printable character");
      property.name = std::string(*name);
      header.elements.back().properties.push_back(std::move(property));
    } else {
      fail(source, lines.number(), "unknown PLY header line " + quoted(line));
    }
  }
  if (!have_format) fail(source, std::nullopt, "PLY header has no 'format' line");
  header.data_offset = std::min(offset, bytes.size());
  header.data_line = lines.number() + 1;
  return header;
}

/// Reads PLY values one at a time from the ascii or binary body.
class PlyValueReader {
 public:
  PlyValueReader(std::string_view body, PlyEncoding encoding, std::int64_t first_line,
                 const std::string& source)
      : body_(body), encoding_(encoding), line_(first_line), source_(source) {}

  double read(PlyType type) {
    return encoding_ == PlyEncoding::ascii ? read_ascii(type) : read_binary(type);
  }
  std::optional<std::int64_t> line() const {
    if (encoding_ == PlyEncoding::ascii) return line_;
    return std::nullopt;
  }
  /// Bytes not read yet; every value takes at least one.
  std::size_t bytes_left() const { return body_.size() - pos_; }

 private:
  double read_ascii(PlyType type) {
    while (pos_ < body_.size() && (is_space(body_[pos_]) || body_[pos_] == '\n')) {
      if (body_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= body_.size()) fail(source_, line_, "the PLY data ends early");
    std::size_t end = pos_;
    while (end < body_.size() && !is_space(body_[end]) && body_[end] != '\n') ++end;
    const std::string_view token = body_.substr(pos_, end - pos_);
    pos_ = end;
    if (type == PlyType::f32 || type == PlyType::f64) {
      const auto value = parse_real(token);
      if (!value) fail(source_, line_, "malformed PLY number " + quoted(token));
      return *value;
    }
    const auto value = parse_integer(token);
    if (!value) fail(source_, line_, "malformed PLY integer " + quoted(token));
    return static_cast<double>(*value);
  }

  template <class T>
  T take() {
    if (pos_ + sizeof(T) > body_.size()) fail(source_, std::nullopt, "the PLY data ends early");
    std::array<char, sizeof(T)> raw;
    std::memcpy(raw.data(), body_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    const bool swap =
        (encoding_ == PlyEncoding::binary_big) != (std::endian::native == std::endian::big);
    if (swap) std::reverse(raw.begin(), raw.end());
    T value;
    std::memcpy(&value, raw.data(), sizeof(T));
    return value;
  }

  double read_binary(PlyType type) {
    switch (type) {
      case PlyType::i8:
        return take<std::int8_t>();
      case PlyType::u8:
        return take<std::uint8_t>();
      case PlyType::i16:
        return take<std::int16_t>();
      case PlyType::u16:
        return take<std::uint16_t>();
      case PlyType::i32:
        return take<std::int32_t>();
      case PlyType::u32:
        return take<std::uint32_t>();
      case PlyType::f32:
        return take<float>();
      case PlyType::f64:
        return take<double>();
    }
    return 0;
  }

  std::string_view body_;
  PlyEncoding encoding_;
  std::size_t pos_ = 0;
  std::int64_t line_;
  const std::string& source_;
};

const PlyProperty* find_list(const PlyElement& element) {
  for (const auto& p : element.properties)
    if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) return &p;
  return nullptr;
}

std::int64_t list_length(double value, const std::string& source,
                         std::optional<std::int64_t> line) {
  if (value < 0 || value > 1e12) fail(source, line, "bad PLY list length");
  return static_cast<std::int64_t>(value);
}

/// Triangles of a strip with -1 restarts; every second triangle of a run is
/// flipped so that all keep the strip's winding.
void add_strip(const std::vector<std::int64_t>& strip, MeshBuilder& builder,
               std::optional<std::int64_t> line) {
  std::size_t run_start = 0;
  for (std::size_t i = 0; i <= strip.size(); ++i) {
    if (i < strip.size() && strip[i] >= 0) continue;
    for (std::size_t k = run_start; k + 2 < i; ++k) {
      if ((k - run_start) % 2 == 0)
        builder.add_triangle(strip[k], strip[k + 1], strip[k + 2], line);
      else
        builder.add_triangle(strip[k + 1], strip[k], strip[k + 2], line);
    }
    run_start = i + 1;
  }
}

Mesh read_ply(std::string_view bytes, const std::string& source, MeshReadReport* report) {
  const PlyHeader header = parse_ply_header(bytes, source);
  PlyValueReader reader(bytes.substr(header.data_offset), header.encoding, header.data_line,
                        source);
  MeshBuilder builder;
  std::vector<std::pair<std::string, std::vector<double>>> attributes;
  bool have_vertices = false;
  std::vector<std::int64_t> list;
  for (const PlyElement& element : header.elements) {
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    const bool is_strip = element.name == "tristrips";
    int xyz_index[3] = {-1, -1, -1};
    std::vector<int> attribute_slot(element.properties.size(), -1);
    if (is_vertex) {
      if (have_vertices) fail(source, std::nullopt, "PLY file has two vertex elements");
      have_vertices = true;
      // Every property of a row takes at least one byte.
      const std::size_t row_capacity = plausible_count(
          element.count, bytes.size() - header.data_offset, element.properties.size());
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const auto& property = element.properties[p];
        if (property.is_list) continue;
        if (property.name == "x")
          xyz_index[0] = static_cast<int>(p);
        else if (property.name == "y")
          xyz_index[1] = static_cast<int>(p);
        else if (property.name == "z")
          xyz_index[2] = static_cast<int>(p);
        else {
          attribute_slot[p] = static_cast<int>(attributes.size());
          attributes.emplace_back(property.name, std::vector<double>());
          attributes.back().second.reserve(row_capacity);
        }
      }
      if (xyz_index[0] < 0 || xyz_index[1] < 0 || xyz_index[2] < 0)
        fail(source, std::nullopt, "PLY vertex element lacks an x, y or z property");
      builder.xyz.reserve(row_capacity * 3);
    }
    const PlyProperty* indices = (is_face || is_strip) ? find_list(element) : nullptr;
    if ((is_face || is_strip) && !indices)
      fail(source, std::nullopt, "PLY element '" + element.name + "' has no vertex_indices list");
    // Rows of an element without properties hold no bytes: nothing to read
    // (and "element e 99999999999" must not spin through empty rows).
    if (element.properties.empty()) continue;
    for (std::int64_t row = 0; row < element.count; ++row) {
      double position[3] = {0, 0, 0};
      for (std::size_t p = 0; p < element.properties.size(); ++p) {
        const PlyProperty& property = element.properties[p];
        if (property.is_list) {
          const std::int64_t n =
              list_length(reader.read(property.count_type), source, reader.line());
          // Checked before allocating: a lying length must not allocate (or
          // zero-fill) gigabytes before the data runs out.
          if (static_cast<std::uint64_t>(n) > reader.bytes_left())
            fail(
                source, reader.line(),
                "PLY list of " + std::to_string(n) + " values is longer than the rest of the file");
          const bool keep = &property == indices;
          if (keep) list.resize(static_cast<std::size_t>(n));
          for (std::int64_t j = 0; j < n; ++j) {
            const double value = reader.read(property.value_type);
            if (keep) list[static_cast<std::size_t>(j)] = static_cast<std::int64_t>(value);
          }
          continue;
        }
        const double value = reader.read(property.value_type);
        if (is_vertex) {
          for (int axis = 0; axis < 3; ++axis)
            if (xyz_index[axis] == static_cast<int>(p)) position[axis] = value;
          if (attribute_slot[p] >= 0)
            attributes[static_cast<std::size_t>(attribute_slot[p])].second.push_back(value);
        }
      }
      if (is_vertex)
        builder.add_vertex(position[0], position[1], position[2], source, reader.line());
      if (is_face) {
        if (list.size() < 3)
          fail(source, reader.line(),
               "PLY face " + std::to_string(row) + " has fewer than 3 corners");
        builder.add_polygon(list, reader.line());
      }
      if (is_strip) add_strip(list, builder, reader.line());
    }
  }
  Mesh mesh = builder.finish(source);
  for (auto& [name, values] : attributes)
    mesh.vertex_attributes[name] =
        Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  if (report) *report = builder.report;
  return mesh;
}

// ---------------------------------------------------------------------------
// STL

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

// ---------------------------------------------------------------------------
// Writers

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

template <class T>
void append_binary(std::string& out, T value) {
  if constexpr (std::endian::native == std::endian::big) {
    std::array<char, sizeof(T)> raw;
    std::memcpy(raw.data(), &value, sizeof(T));
    std::reverse(raw.begin(), raw.end());
    out.append(raw.data(), sizeof(T));
  } else {
    out.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
}

/// 32-bit float formats (STL, single-precision PLY) cannot hold every
/// double: a coordinate beyond +-FLT_MAX would be written as infinity, a
/// file no reader accepts back.
void check_positions_fit_float(const Mesh& mesh, const char* format) {
  for (Eigen::Index v = 0; v < mesh.vertex_count(); ++v)
    for (int axis = 0; axis < 3; ++axis)
      if (std::abs(mesh.V(v, axis)) > std::numeric_limits<float>::max())
        throw InputError("vertex " + std::to_string(v) + " has a coordinate beyond the range of " +
                         format + "'s 32-bit floats");
}

void check_attributes(const Mesh& mesh) {
  for (const auto& [name, values] : mesh.vertex_attributes) {
    if (name.empty() || std::any_of(name.begin(), name.end(), [](unsigned char c) {
          return std::isspace(c) || !std::isprint(c);
        }))
      throw InputError("vertex attribute name '" + name + "' cannot be a PLY property name");
    if (name == "x" || name == "y" || name == "z")
      throw InputError("vertex attribute '" + name + "' clashes with a position property");
    if (values.size() != mesh.vertex_count())
      throw InputError("vertex attribute '" + name + "' has " + std::to_string(values.size()) +
                       " values for " + std::to_string(mesh.vertex_count()) + " vertices");
  }
}

/// One text line per face: `prefix` then the three indices plus `base`.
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

/// One text line per vertex: `prefix` then x y z.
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

std::string ply_bytes(const Mesh& mesh, const MeshWriteOptions& options) {
  check_attributes(mesh);
  if (options.ply_single_precision) check_positions_fit_float(mesh, "single-precision PLY");
  std::string out;
  const char* scalar = options.ply_single_precision ? "float" : "double";
  out += "ply\nformat ";
  out += options.ply_binary ? "binary_little_endian" : "ascii";
  out += " 1.0\ncomment written by persuade\nelement vertex ";
  append_number(out, static_cast<std::int64_t>(mesh.vertex_count()));
  out += "\n";
  for (const char* axis : {"x", "y", "z"})
    out += std::string("property ") + scalar + " " + axis + "\n";
  for (const auto& [name, values] : mesh.vertex_attributes)
    out += std::string("property ") + scalar + " " + name + "\n";
  out += "element face ";
  append_number(out, static_cast<std::int64_t>(mesh.face_count()));
  out += "\nproperty list uchar int vertex_indices\nend_header\n";
  const auto put = [&](double value) {
    if (!options.ply_binary) {
      append_number(out, options.ply_single_precision
                             ? static_cast<double>(static_cast<float>(value))
                             : value);
    } else if (options.ply_single_precision) {
      append_binary(out, static_cast<float>(value));
    } else {
      append_binary(out, value);
    }
  };
  for (Eigen::Index v = 0; v < mesh.vertex_count(); ++v) {
    for (int axis = 0; axis < 3; ++axis) {
      put(mesh.V(v, axis));
      if (!options.ply_binary) out += ' ';
    }
    for (const auto& [name, values] : mesh.vertex_attributes) {
      put(values[v]);
      if (!options.ply_binary) out += ' ';
    }
    if (!options.ply_binary) out.back() = '\n';
  }
  if (!options.ply_binary) {
    append_face_lines(out, mesh, "3", 0);
    return out;
  }
  for (Eigen::Index f = 0; f < mesh.face_count(); ++f) {
    append_binary(out, std::uint8_t{3});
    for (int k = 0; k < 3; ++k) append_binary(out, static_cast<std::int32_t>(mesh.F(f, k)));
  }
  return out;
}

std::string obj_bytes(const Mesh& mesh) {
  std::string out = "# written by persuade\n";
  append_vertex_lines(out, mesh, "v");
  append_face_lines(out, mesh, "f", 1);
  return out;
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

}  // namespace

MeshFormat mesh_format_from_path(const std::filesystem::path& path) {
  const std::string extension = lower(path.extension().string());
  if (extension == ".ply") return MeshFormat::ply;
  if (extension == ".obj") return MeshFormat::obj;
  if (extension == ".off") return MeshFormat::off;
  if (extension == ".stl") return MeshFormat::stl;
  fail(path.string(), std::nullopt,
       "unknown mesh format '" + path.extension().string() +
           "' (expected .ply, .obj, .off or .stl)");
}

Mesh read_mesh_from_memory(const std::string& bytes, MeshFormat format,
                           const std::string& source_name, MeshReadReport* report) {
  MeshReadReport local;
  MeshReadReport* sink = report ? report : &local;
  if (bytes.empty()) fail(source_name, std::nullopt, "the file is empty");
  Mesh mesh;
  switch (format) {
    case MeshFormat::ply:
      mesh = read_ply(bytes, source_name, sink);
      break;
    case MeshFormat::obj:
      mesh = read_obj(bytes, source_name, sink);
      break;
    case MeshFormat::off:
      mesh = read_off(bytes, source_name, sink);
      break;
    case MeshFormat::stl:
      mesh = read_stl(bytes, source_name, sink);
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
    fail(path.string(), std::nullopt, "is a directory, not a mesh file");
  return read_mesh_from_memory(persuade::read_file(path), format, path.string(), report);
}

std::string mesh_to_bytes(const Mesh& mesh, MeshFormat format, const MeshWriteOptions& options) {
  switch (format) {
    case MeshFormat::ply:
      return ply_bytes(mesh, options);
    case MeshFormat::obj:
      return obj_bytes(mesh);
    case MeshFormat::off:
      return off_bytes(mesh);
    case MeshFormat::stl:
      return stl_bytes(mesh);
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
