#include <string>

#include "gl.hpp"
#include "gl_context_impl.hpp"
#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"

namespace persuade::stimulus {
namespace {

std::string gl_string(GLenum name) {
  const auto* s = reinterpret_cast<const char*>(glGetString(name));
  return s != nullptr ? s : "";
}

}  // namespace

GlBackend parse_gl_backend(std::string_view name) {
  if (name == "egl") return GlBackend::egl;
  if (name == "glfw") return GlBackend::glfw;
  std::string message = "unknown render backend '" + std::string(name) + "' (expected egl or glfw";
  const std::string hint = text::nearest(name, {"egl", "glfw"});
  if (!hint.empty()) message += "; did you mean '" + hint + "'?";
  throw InputError(message + ")");
}

std::string_view to_string(GlBackend backend) {
  return backend == GlBackend::egl ? "egl" : "glfw";
}

std::string GlContext::renderer() const {
  return gl_string(GL_RENDERER);
}
std::string GlContext::version() const {
  return gl_string(GL_VERSION);
}

void require_gl33(GlBackend backend) {
  GLint major = 0, minor = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  if (major * 10 + minor < 33) {
    throw RunError("OpenGL 3.3 core is not available from the " + std::string(to_string(backend)) +
                   " backend (context reports " + gl_string(GL_VERSION) + ")");
  }
}

std::unique_ptr<GlContext> create_offscreen_context(GlBackend backend) {
  return backend == GlBackend::egl ? create_egl_context() : create_glfw_hidden_context();
}

}  // namespace persuade::stimulus
