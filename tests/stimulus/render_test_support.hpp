#pragma once
// Helpers shared by the stimulus tests.
#include <memory>
#include <optional>

#include "persuade/core/camera.hpp"
#include "persuade/stimulus/renderer.hpp"

namespace persuade::testing {

/// One EGL renderer per test binary (context creation costs ~50 ms).
stimulus::Renderer& shared_renderer();

/// Ray/sphere intersection through pixel centre (x + 0.5, y + 0.5): the
/// nearest hit point, or nullopt.
std::optional<Vec3> hit_sphere(const CameraSpec& camera, int x, int y, const Vec3& center,
                               double radius);

}  // namespace persuade::testing
