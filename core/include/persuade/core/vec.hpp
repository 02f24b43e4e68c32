#pragma once
// Small fixed-size vector/matrix math for specs shared across modules.
// (Heavy numerics live in filter/ with Eigen; core stays dependency-free.)
#include <array>
#include <cmath>

namespace persuade {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  bool operator==(const Vec3&) const = default;
};
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(const Vec3& a) { return a * (1.0 / norm(a)); }

/// Column-major 4x4 matrix, as OpenGL expects (m[col*4 + row]).
struct Mat4 {
  std::array<double, 16> m{};
  static Mat4 identity();
  double& at(int row, int col) { return m[col * 4 + row]; }
  double at(int row, int col) const { return m[col * 4 + row]; }
  Mat4 operator*(const Mat4& o) const;
  std::array<double, 4> operator*(const std::array<double, 4>& v) const;
};

}  // namespace persuade
