#include "persuade/core/camera.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <vector>

#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"

namespace persuade {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

Vec3 parse_vec3(std::string_view value, std::string_view key) {
  const auto v = text::require_doubles(value, 3, "camera spec key '" + std::string(key) + "'");
  return {v[0], v[1], v[2]};
}

double parse_positive(std::string_view value, std::string_view key) {
  const std::string what = "camera spec key '" + std::string(key) + "'";
  const double v = text::require_double(value, what);
  if (!(v > 0) || !std::isfinite(v)) throw InputError(what + ": must be positive");
  return v;
}

void parse_size(std::string_view value, CameraSpec& camera) {
  const auto x = value.find('x');
  const std::string what = "camera spec key 'size'";
  if (x == std::string_view::npos) throw InputError(what + ": expected WxH, got '" + std::string(value) + "'");
  const auto w = text::require_int(value.substr(0, x), what);
  const auto h = text::require_int(value.substr(x + 1), what);
  if (w <= 0 || h <= 0 || w > 32768 || h > 32768) {
    throw InputError(what + ": width and height must be in 1..32768");
  }
  camera.width = static_cast<int>(w);
  camera.height = static_cast<int>(h);
}

struct Basis {
  Vec3 side, up, forward;
};

Basis basis_of(const CameraSpec& c) {
  const Vec3 forward = normalized(c.target - c.eye);
  const Vec3 side = normalized(cross(forward, c.up));
  return {side, cross(side, forward), forward};
}

}  // namespace

CameraSpec CameraSpec::parse(std::string_view spec) {
  static const std::vector<std::string> keys{"eye",  "target", "up",   "fov",
                                             "size", "ortho",  "near", "far"};
  CameraSpec c;
  for (auto item : text::split(spec, ';')) {
    item = text::trim(item);
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string_view::npos) {
      throw InputError("camera spec: expected key=value, got '" + std::string(item) + "'");
    }
    const auto key = text::trim(item.substr(0, eq));
    const auto value = text::trim(item.substr(eq + 1));
    if (key == "eye") c.eye = parse_vec3(value, key);
    else if (key == "target") c.target = parse_vec3(value, key);
    else if (key == "up") c.up = parse_vec3(value, key);
    else if (key == "fov") c.fov_deg = parse_positive(value, key);
    else if (key == "size") parse_size(value, c);
    else if (key == "ortho") c.ortho_height = parse_positive(value, key);
    else if (key == "near") c.near_plane = parse_positive(value, key);
    else if (key == "far") c.far_plane = parse_positive(value, key);
    else {
      std::string message = "camera spec: unknown key '" + std::string(key) + "'";
      const std::string hint = text::nearest(key, keys);
      if (!hint.empty()) message += " (did you mean '" + hint + "'?)";
      throw InputError(message);
    }
  }
  if (!(c.fov_deg < 180.0)) throw InputError("camera spec key 'fov': must be below 180 degrees");
  if (norm(c.target - c.eye) <= 0) throw InputError("camera spec: eye and target coincide");
  const Vec3 f = c.target - c.eye;
  if (norm(cross(f, c.up)) <= 1e-12 * norm(f) * norm(c.up)) {
    throw InputError("camera spec key 'up': parallel to the view direction (or zero)");
  }
  if (c.near_plane && c.far_plane && !(*c.near_plane < *c.far_plane)) {
    throw InputError("camera spec: near must be smaller than far");
  }
  return c;
}

std::string CameraSpec::to_string() const {
  std::ostringstream os;
  os.precision(17);
  const auto vec = [&os](const Vec3& v) { os << v.x << ',' << v.y << ',' << v.z; };
  os << "eye=";
  vec(eye);
  os << ";target=";
  vec(target);
  os << ";up=";
  vec(up);
  os << ";fov=" << fov_deg << ";size=" << width << 'x' << height;
  if (ortho_height) os << ";ortho=" << *ortho_height;
  if (near_plane) os << ";near=" << *near_plane;
  if (far_plane) os << ";far=" << *far_plane;
  return os.str();
}

Mat4 CameraSpec::view_matrix() const {
  const Basis b = basis_of(*this);
  Mat4 m = Mat4::identity();
  const Vec3 rows[3] = {b.side, b.up, b.forward * -1.0};
  for (int r = 0; r < 3; ++r) {
    m.at(r, 0) = rows[r].x;
    m.at(r, 1) = rows[r].y;
    m.at(r, 2) = rows[r].z;
    m.at(r, 3) = -dot(rows[r], eye);
  }
  return m;
}

Mat4 CameraSpec::projection_matrix(double near_z, double far_z) const {
  Mat4 m;
  if (ortho_height) {
    const double h = *ortho_height;
    const double w = h * aspect();
    m.at(0, 0) = 2.0 / w;
    m.at(1, 1) = 2.0 / h;
    m.at(2, 2) = -2.0 / (far_z - near_z);
    m.at(2, 3) = -(far_z + near_z) / (far_z - near_z);
    m.at(3, 3) = 1.0;
  } else {
    const double f = 1.0 / std::tan(0.5 * fov_deg * kDegToRad);
    m.at(0, 0) = f / aspect();
    m.at(1, 1) = f;
    m.at(2, 2) = (far_z + near_z) / (near_z - far_z);
    m.at(2, 3) = 2.0 * far_z * near_z / (near_z - far_z);
    m.at(3, 2) = -1.0;
  }
  return m;
}

ProjectedPoint CameraSpec::project(const Vec3& world) const {
  const Basis b = basis_of(*this);
  const Vec3 rel = world - eye;
  const double xe = dot(rel, b.side);
  const double ye = dot(rel, b.up);
  const double depth = dot(rel, b.forward);
  ProjectedPoint p;
  p.view_depth = depth;
  double ndc_x = 0, ndc_y = 0;
  if (ortho_height) {
    ndc_x = xe / (0.5 * *ortho_height * aspect());
    ndc_y = ye / (0.5 * *ortho_height);
    p.in_front = true;
  } else {
    p.in_front = depth > 0;
    const double f = 1.0 / std::tan(0.5 * fov_deg * kDegToRad);
    const double safe_depth = depth != 0 ? depth : 1e-300;
    ndc_x = f / aspect() * xe / safe_depth;
    ndc_y = f * ye / safe_depth;
  }
  p.u = 0.5 * (ndc_x + 1.0) * width;
  p.v = 0.5 * (1.0 - ndc_y) * height;
  return p;
}

void CameraSpec::pixel_ray(double u, double v, Vec3& origin, Vec3& direction) const {
  const Basis b = basis_of(*this);
  const double ndc_x = 2.0 * u / width - 1.0;
  const double ndc_y = 1.0 - 2.0 * v / height;
  if (ortho_height) {
    const double half_h = 0.5 * *ortho_height;
    origin = eye + b.side * (ndc_x * half_h * aspect()) + b.up * (ndc_y * half_h);
    direction = b.forward;
  } else {
    const double t = std::tan(0.5 * fov_deg * kDegToRad);
    origin = eye;
    direction = normalized(b.side * (ndc_x * t * aspect()) + b.up * (ndc_y * t) + b.forward);
  }
}

}  // namespace persuade
