#include "persuade/core/vec.hpp"

namespace persuade {

Mat4 Mat4::identity() {
  Mat4 r;
  for (int i = 0; i < 4; ++i) r.at(i, i) = 1.0;
  return r;
}

Mat4 Mat4::operator*(const Mat4& o) const {
  Mat4 r;
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += at(row, k) * o.at(k, col);
      r.at(row, col) = s;
    }
  }
  return r;
}

std::array<double, 4> Mat4::operator*(const std::array<double, 4>& v) const {
  std::array<double, 4> r{};
  for (int row = 0; row < 4; ++row) {
    double s = 0;
    for (int k = 0; k < 4; ++k) s += at(row, k) * v[static_cast<std::size_t>(k)];
    r[static_cast<std::size_t>(row)] = s;
  }
  return r;
}

}  // namespace persuade
