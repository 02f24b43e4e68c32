#include "render_test_support.hpp"

#include <cmath>

namespace persuade::testing {

stimulus::Renderer& shared_renderer() {
  static stimulus::Renderer renderer(stimulus::GlBackend::egl);
  return renderer;
}

std::optional<Vec3> hit_sphere(const CameraSpec& camera, int x, int y, const Vec3& center,
                               double radius) {
  Vec3 origin, direction;
  camera.pixel_ray(x + 0.5, y + 0.5, origin, direction);
  const Vec3 oc = origin - center;
  const double b = dot(oc, direction);
  const double c = dot(oc, oc) - radius * radius;
  const double discriminant = b * b - c;
  if (discriminant < 0) return std::nullopt;
  const double t = -b - std::sqrt(discriminant);
  return origin + direction * t;
}

}  // namespace persuade::testing
