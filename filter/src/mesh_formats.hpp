#pragma once
// Building blocks of the mesh readers and writers (one source file per
// format), and the per-format entry points mesh_io.cpp dispatches to.
//
// The readers are hand-written rather than OpenMesh's: OpenMesh 9
// builds a half-edge mesh, so it silently drops non-manifold faces, reads the
// `tristrips` element as zero faces while reporting success, and prints to
// stderr. An indexed reader keeps vertex identity and reports exact lines.
// (tests/filter_core compares these readers against OpenMesh where it works.)
#include <fast_float/fast_float.h>
#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "persuade/filter/mesh.hpp"
#include "persuade/filter/mesh_io.hpp"

namespace persuade::filter::detail {

// ---------------------------------------------------------------------------
// Reading

[[noreturn]] void fail(const std::string& source, std::optional<std::int64_t> line,
                       const std::string& message);

inline bool is_space(char c) {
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

inline std::optional<double> parse_real(std::string_view token) {
  double value = 0;
  const char* begin = token.data();
  const char* end = begin + token.size();
  if (begin != end && *begin == '+') ++begin;  // fast_float rejects a leading '+'
  const auto result = fast_float::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

inline std::optional<std::int64_t> parse_integer(std::string_view token) {
  std::int64_t value = 0;
  const char* begin = token.data();
  const char* end = begin + token.size();
  if (begin != end && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

/// A token for a message: quoted, cut after 40 characters.
std::string quoted(std::string_view token);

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

  /// Range-checks the indices and builds the Mesh.
  Mesh finish(const std::string& source);
};

/// Reads "x y z" (further numbers ignored) from a text line.
void add_text_vertex(Tokens& tokens, MeshBuilder& builder, const std::string& source,
                     std::int64_t line);

/// A count from a header: a non-negative integer, else InputError "missing/malformed <what>".
std::int64_t parse_count(std::optional<std::string_view> token, const std::string& source,
                         std::int64_t line, const char* what);

/// How many of `count` items a header declares to reserve room for: never
/// more than the rest of the file could hold at `min_bytes` each, so a lying
/// header ("element vertex 9999999999") cannot make the reader allocate
/// gigabytes before it finds out the data is missing.
std::size_t plausible_count(std::int64_t count, std::size_t bytes_left, std::size_t min_bytes);

// ---------------------------------------------------------------------------
// Writing

void append_number(std::string& out, double value);
void append_number(std::string& out, std::int64_t value);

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
void check_positions_fit_float(const Mesh& mesh, const char* format);

/// One text line per face: `prefix` then the three indices plus `base`.
void append_face_lines(std::string& out, const Mesh& mesh, const char* prefix, int base);

/// One text line per vertex: `prefix` then x y z.
void append_vertex_lines(std::string& out, const Mesh& mesh, const char* prefix);

// ---------------------------------------------------------------------------
// The formats

Mesh read_obj(std::string_view text, const std::string& source, MeshReadReport* report);
Mesh read_off(std::string_view text, const std::string& source, MeshReadReport* report);
Mesh read_ply(std::string_view bytes, const std::string& source, MeshReadReport* report);
Mesh read_stl(std::string_view bytes, const std::string& source, MeshReadReport* report);

std::string obj_bytes(const Mesh& mesh);
std::string off_bytes(const Mesh& mesh);
std::string ply_bytes(const Mesh& mesh, const MeshWriteOptions& options);
std::string stl_bytes(const Mesh& mesh);

}  // namespace persuade::filter::detail
