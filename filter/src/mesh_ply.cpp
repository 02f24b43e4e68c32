// PLY (ascii and binary, faces and triangle strips): reading and writing.
#include "mesh_formats.hpp"

#include <cctype>
#include <utility>

#include "persuade/core/error.hpp"

namespace persuade::filter::detail {
namespace {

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

}  // namespace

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

}  // namespace persuade::filter::detail
