#include "glfw_window.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdlib>
#include <mutex>
#include <string>

#include "gl_context_impl.hpp"
#include "persuade/core/error.hpp"

namespace persuade::stimulus {
namespace {

std::mutex g_glfw_mutex;
int g_glfw_users = 0;
std::string g_last_glfw_error;

void record_glfw_error(int /*code*/, const char* description) {
  g_last_glfw_error = description != nullptr ? description : "";
}

void acquire_glfw() {
  std::lock_guard lock(g_glfw_mutex);
  if (g_glfw_users == 0) {
    const char* display = std::getenv("DISPLAY");
    if (display == nullptr || *display == '\0') {
      throw RunError(
          "glfw backend: no X display (DISPLAY is not set); use --backend egl or run under "
          "xvfb-run");
    }
    glfwSetErrorCallback(record_glfw_error);
    if (glfwInit() != GLFW_TRUE) {
      throw RunError("glfw backend: cannot open X display '" + std::string(display) + "' (" +
                     g_last_glfw_error + ")");
    }
  }
  ++g_glfw_users;
}

void release_glfw() {
  std::lock_guard lock(g_glfw_mutex);
  if (--g_glfw_users == 0) glfwTerminate();
}

class GlfwHiddenContext final : public GlContext {
 public:
  GlfwHiddenContext() : window_(WindowRequest{64, 64, false, false, false, "persuade"}) {}
  void make_current() override { window_.make_current(); }
  GlBackend backend() const override { return GlBackend::glfw; }

 private:
  GlfwWindow window_;
};

}  // namespace

GlfwWindow::GlfwWindow(const WindowRequest& request) {
  acquire_glfw();
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, request.visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_DECORATED, request.decorated ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_AUTO_ICONIFY, GLFW_FALSE);
  glfwWindowHint(GLFW_RESIZABLE, request.resizable ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_FOCUSED, request.focus_on_show ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_FOCUS_ON_SHOW, request.focus_on_show ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SAMPLES, 0);
  GLFWmonitor* monitor = request.fullscreen ? glfwGetPrimaryMonitor() : nullptr;
  release_current_egl_context();
  window_ =
      glfwCreateWindow(request.width, request.height, request.title.c_str(), monitor, nullptr);
  if (window_ == nullptr) {
    const std::string why = g_last_glfw_error;
    release_glfw();
    throw RunError("OpenGL 3.3 core is not available from the glfw backend (" + why + ")");
  }
  make_current();
  try {
    require_gl33(GlBackend::glfw);
  } catch (...) {
    glfwDestroyWindow(window_);
    release_glfw();
    throw;
  }
}

GlfwWindow::~GlfwWindow() {
  glfwDestroyWindow(window_);
  release_glfw();
}

void GlfwWindow::make_current() {
  release_current_egl_context();
  glfwMakeContextCurrent(window_);
}

void release_current_glfw_context() {
  std::lock_guard lock(g_glfw_mutex);
  if (g_glfw_users > 0 && glfwGetCurrentContext() != nullptr) glfwMakeContextCurrent(nullptr);
}

void GlfwWindow::framebuffer_size(int& width, int& height) const {
  glfwGetFramebufferSize(window_, &width, &height);
}

int GlfwWindow::monitor_refresh_hz() const {
  GLFWmonitor* monitor = glfwGetWindowMonitor(window_);
  if (monitor == nullptr) monitor = glfwGetPrimaryMonitor();
  if (monitor == nullptr) return 0;
  const GLFWvidmode* mode = glfwGetVideoMode(monitor);
  return mode != nullptr ? mode->refreshRate : 0;
}

std::unique_ptr<GlContext> create_glfw_hidden_context() {
  return std::make_unique<GlfwHiddenContext>();
}

}  // namespace persuade::stimulus
