#pragma once
// Private: GLFW windows with an OpenGL 3.3 core context (hidden for
// offscreen work, visible or full screen for the presenter and selector).
#include <string>

struct GLFWwindow;
struct GLFWmonitor;

namespace persuade::stimulus {

struct WindowRequest {
  int width = 1280;
  int height = 1024;
  bool visible = false;
  bool fullscreen = false;  ///< on the primary monitor, at width x height
  bool decorated = true;
  std::string title = "persuade";
  bool resizable = true;  ///< GLFW's default
  /// false: showing the window does not take keyboard focus (the monitor
  /// leaves the subject's key presses to the presenter).
  bool focus_on_show = true;
};

/// Owns one GLFW window; glfwInit/glfwTerminate are reference counted across
/// windows. Use from the main thread only (a GLFW rule).
class GlfwWindow {
 public:
  /// Throws RunError "glfw backend: no X display (DISPLAY is not set); ..."
  /// or "OpenGL 3.3 core is not available from the glfw backend".
  explicit GlfwWindow(const WindowRequest& request);
  ~GlfwWindow();
  GlfwWindow(const GlfwWindow&) = delete;
  GlfwWindow& operator=(const GlfwWindow&) = delete;

  GLFWwindow* handle() const { return window_; }
  void make_current();
  /// Framebuffer size in pixels.
  void framebuffer_size(int& width, int& height) const;
  /// Refresh rate the monitor reports (0 when unknown, as under Xvfb).
  int monitor_refresh_hz() const;

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace persuade::stimulus
