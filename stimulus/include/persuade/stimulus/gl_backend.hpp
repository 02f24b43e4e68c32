#pragma once
// OpenGL 3.3 core contexts, chosen by name like polyscope's backends:
//   "egl"   EGL surfaceless on Mesa (EGL_PLATFORM_SURFACELESS_MESA): no X
//           display at all; the default for batch rendering.
//   "glfw"  a GLFW window (hidden for offscreen rendering, visible for the
//           presenter and the selection window); needs an X display
//           (DISPLAY, e.g. under xvfb-run).
// No GL header is included here; GL types stay inside stimulus/src.
#include <memory>
#include <string>
#include <string_view>

namespace persuade::stimulus {

enum class GlBackend { egl, glfw };

/// "egl" or "glfw". Throws InputError "unknown render backend 'x' (expected
/// egl or glfw)" with a did-you-mean hint.
GlBackend parse_gl_backend(std::string_view name);
std::string_view to_string(GlBackend backend);

/// An OpenGL 3.3 core context, current on the creating thread. Not
/// thread-safe: use it from the thread that created it.
class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual void make_current() = 0;
  virtual GlBackend backend() const = 0;
  /// GL_RENDERER and GL_VERSION of the context ("llvmpipe (LLVM 15.0.6, 256 bits)").
  std::string renderer() const;
  std::string version() const;
};

/// A context for offscreen rendering into framebuffer objects. Throws
/// RunError when the backend is unavailable, with one of:
///   "glfw backend: no X display (DISPLAY is not set); use --backend egl or run under xvfb-run"
///   "egl backend: <what failed> (EGL error 0x....)"
///   "OpenGL 3.3 core is not available from the <backend> backend"
std::unique_ptr<GlContext> create_offscreen_context(GlBackend backend);

}  // namespace persuade::stimulus
