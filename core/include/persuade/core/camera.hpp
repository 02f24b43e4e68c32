#pragma once
// Camera spec shared by the filter's screen-space ROI brush, the renderer and
// the protocol, so a pixel means the same thing everywhere.
//
// Spec string: "eye=x,y,z;target=x,y,z;up=x,y,z;fov=deg;size=WxH"
// with optional ";ortho=H" (orthographic, H = visible world height) and
// ";near=n;far=f" (otherwise the renderer picks them from the scene bounds).
// fov is the *vertical* field of view in degrees.
//
// Pixel convention: u to the right, v downwards, origin at the top-left
// corner of the image; pixel (i, j) covers [i, i+1) x [j, j+1), so its centre
// is (i + 0.5, j + 0.5). This matches the PNGs the renderer writes.
#include <optional>
#include <string>
#include <string_view>

#include "persuade/core/vec.hpp"

namespace persuade {

struct ProjectedPoint {
  double u = 0;          ///< pixels, right
  double v = 0;          ///< pixels, down
  double view_depth = 0; ///< distance along the view direction (> 0 in front)
  bool in_front = false;
};

struct CameraSpec {
  Vec3 eye{0, 0, 3};
  Vec3 target{0, 0, 0};
  Vec3 up{0, 1, 0};
  double fov_deg = 45.0;
  int width = 1280;
  int height = 1024;
  std::optional<double> ortho_height;  ///< orthographic when set
  std::optional<double> near_plane;
  std::optional<double> far_plane;

  /// Throws InputError naming the key that is wrong (unknown key, bad
  /// number, degenerate up vector, eye == target, fov outside (0, 180)).
  static CameraSpec parse(std::string_view spec);
  std::string to_string() const;

  double aspect() const { return static_cast<double>(width) / height; }
  /// World -> eye transform (OpenGL lookAt).
  Mat4 view_matrix() const;
  /// Eye -> clip transform (OpenGL perspective/ortho) for the given planes.
  Mat4 projection_matrix(double near_z, double far_z) const;
  /// World point to image pixels, using the same matrices the renderer uses.
  ProjectedPoint project(const Vec3& world) const;
  /// World-space ray through pixel position (u, v): origin and unit direction.
  void pixel_ray(double u, double v, Vec3& origin, Vec3& direction) const;
};

}  // namespace persuade
