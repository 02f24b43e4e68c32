#pragma once
// Private: backend factories behind create_offscreen_context().
#include <memory>

#include "persuade/stimulus/gl_backend.hpp"

namespace persuade::stimulus {

std::unique_ptr<GlContext> create_egl_context();
std::unique_ptr<GlContext> create_glfw_hidden_context();

/// Throws RunError "OpenGL 3.3 core is not available from the <backend>
/// backend (context reports <version>)" when the current context is older.
void require_gl33(GlBackend backend);

/// Under libglvnd a thread cannot keep a GLX (GLFW) and an EGL context
/// current at once: each backend releases the other's before its own
/// make-current. Both are no-ops when nothing of that kind is current.
void release_current_glfw_context();
void release_current_egl_context();

}  // namespace persuade::stimulus
