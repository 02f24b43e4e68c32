#include "persuade/stimulus/gaze_monitor.hpp"

#include "gl.hpp"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <deque>

#include "glfw_window.hpp"
#include "persuade/core/error.hpp"

namespace persuade::stimulus {
namespace {

// Sizes on the monitor, in monitor pixels (independent of the scale, so the
// gaze stays visible in a small window).
constexpr int kMarkerPx = 11;
constexpr int kTrailPx = 3;
constexpr int kLossFramePx = 4;

// The subject-screen-to-window mapping: letterboxed, aspect kept.
struct View {
  int fb_width = 0, fb_height = 0;
  double scale = 1, left = 0, top = 0;  // top-left of the screen in the window
};

View fit(int fb_width, int fb_height, int screen_width, int screen_height) {
  View v;
  v.fb_width = fb_width;
  v.fb_height = fb_height;
  v.scale = std::min(double(fb_width) / screen_width, double(fb_height) / screen_height);
  v.left = (fb_width - screen_width * v.scale) / 2;
  v.top = (fb_height - screen_height * v.scale) / 2;
  return v;
}

float unit(std::uint8_t c) {
  return float(c) / 255.0f;
}

// Pixels of the mask on its region boundary, widened by one pixel each side
// so a 1-pixel outline survives the monitor's downscaling.
std::vector<std::uint8_t> outline_of(const Image& mask) {
  const int w = mask.width, h = mask.height;
  const auto inside = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h && mask.at(x, y) != 0;
  };
  std::vector<std::uint8_t> edge(std::size_t(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!inside(x, y)) continue;
      if (inside(x - 1, y) && inside(x + 1, y) && inside(x, y - 1) && inside(x, y + 1)) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (x + dx >= 0 && y + dy >= 0 && x + dx < w && y + dy < h)
            edge[std::size_t(y + dy) * w + x + dx] = 1;
        }
      }
    }
  }
  return edge;
}

}  // namespace

struct GazeMonitor::Impl {
  MonitorConfig config;
  PresenterConfig screen_config;
  std::unique_ptr<GlfwWindow> window;
  Image image;  // RGB copy of the stimulus, with the ROI outline baked in
  gl::Texture texture;
  gl::Framebuffer fbo;
  // The mirrored screen at the window's size, redrawn only when it changes.
  gl::Texture cache_texture;
  gl::Framebuffer cache_fbo;
  int cache_width = 0, cache_height = 0;
  bool cache_valid = false;
  Screen screen = Screen::blank;
  double target_x = 0, target_y = 0;
  std::deque<GazeSample> trail;
  std::string status;
  std::string shown_title;
  TimeUs last_draw_us = 0;
  std::int64_t drawn = 0, skipped = 0;
  double cost_us = 0;
  bool hidden = false;  // closed by the experimenter

  Impl(const MonitorConfig& c, const PresenterConfig& s) : config(c), screen_config(s) {
    WindowRequest request;
    request.width = config.width_px;
    request.height = config.height_px;
    request.visible = config.visible;
    request.decorated = true;
    request.resizable = true;
    request.focus_on_show = false;
    request.title = config.title;
    window = std::make_unique<GlfwWindow>(request);
    // Never wait for a vertical blank on the monitor's swaps.
    glfwSwapInterval(0);
    place_window();
    shown_title = config.title;
    // A first frame now, before the subject's: the window is mapped and the
    // driver's buffers are allocated outside any timed frame.
    render();
    glfwSwapBuffers(window->handle());
  }

  // Away from the subject's window: on a second monitor when there is one,
  // else right of the subject's window when it fits on the screen.
  void place_window() {
    int count = 0;
    GLFWmonitor** monitors = glfwGetMonitors(&count);
    if (count > 1) {
      int x = 0, y = 0;
      glfwGetMonitorPos(monitors[1], &x, &y);
      glfwSetWindowPos(window->handle(), x + 40, y + 40);
      return;
    }
    const GLFWvidmode* mode = count == 1 ? glfwGetVideoMode(monitors[0]) : nullptr;
    if (!screen_config.fullscreen && mode != nullptr &&
        screen_config.width_px + config.width_px <= mode->width)
      glfwSetWindowPos(window->handle(), screen_config.width_px, 0);
  }

  void fill_rect(const View& v, int x, int y_top, int w, int h, float r, float g, float b) {
    if (w <= 0 || h <= 0) return;
    glScissor(x, v.fb_height - y_top - h, w, h);
    glClearColor(r, g, b, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
  }
  void fill_rect(const View& v, int x, int y_top, int w, int h, const std::uint8_t* rgb,
                 float shade = 1) {
    fill_rect(v, x, y_top, w, h, unit(rgb[0]) * shade, unit(rgb[1]) * shade, unit(rgb[2]) * shade);
  }
  // A subject-screen rectangle, scaled (at least one monitor pixel).
  void fill_screen_rect(const View& v, double x, double y, double w, double h, float grey) {
    const int x0 = int(std::floor(v.left + x * v.scale)), y0 = int(std::floor(v.top + y * v.scale));
    const int x1 = std::max(x0 + 1, int(std::ceil(v.left + (x + w) * v.scale)));
    const int y1 = std::max(y0 + 1, int(std::ceil(v.top + (y + h) * v.scale)));
    fill_rect(v, x0, y0, x1 - x0, y1 - y0, grey, grey, grey);
  }
  // A square of `size` monitor pixels centred on a subject-screen point.
  void fill_marker(const View& v, double x, double y, int size, const std::uint8_t* rgb,
                   float shade = 1) {
    const int cx = int(std::lround(v.left + x * v.scale)), cy = int(std::lround(v.top + y * v.scale));
    fill_rect(v, cx - size / 2, cy - size / 2, size, size, rgb, shade);
  }

  View current_view() const {
    int w = 0, h = 0;
    window->framebuffer_size(w, h);
    return fit(std::max(w, 1), std::max(h, 1), screen_config.width_px, screen_config.height_px);
  }

  void draw_screen(const View& v) {
    const int sw = screen_config.width_px, sh = screen_config.height_px;
    fill_rect(v, 0, 0, v.fb_width, v.fb_height, MonitorColours::letterbox);
    const auto grey = float(std::clamp(screen_config.background_gray, 0.0, 1.0));
    fill_screen_rect(v, 0, 0, sw, sh, grey);
    if (screen == Screen::stimulus && !image.empty()) {
      // Blits obey the scissor test: draw the image with it off.
      glDisable(GL_SCISSOR_TEST);
      const ScreenRect r = stimulus_rect(screen_config, image.width, image.height);
      const double x = std::trunc(r.x_px), y = std::trunc(r.y_px);
      const auto wx0 = GLint(std::lround(v.left + x * v.scale));
      const auto wx1 = GLint(std::lround(v.left + (x + r.width_px) * v.scale));
      const auto top = GLint(std::lround(v.top + y * v.scale));
      const auto bottom = GLint(std::lround(v.top + (y + r.height_px) * v.scale));
      glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo.get());
      // Texture row 0 is the image's top row: flip while copying.
      glBlitFramebuffer(0, 0, image.width, image.height, wx0, v.fb_height - top, wx1,
                        v.fb_height - bottom, GL_COLOR_BUFFER_BIT, GL_LINEAR);
      glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
      glEnable(GL_SCISSOR_TEST);
    } else if (screen == Screen::fixation) {
      const double len = screen_config.fixation_size_px, t = screen_config.fixation_thickness_px;
      const double cx = sw / 2, cy = sh / 2;
      fill_screen_rect(v, cx - std::floor(len / 2), cy - std::floor(t / 2), len, t, 0);
      fill_screen_rect(v, cx - std::floor(t / 2), cy - std::floor(len / 2), t, len, 0);
    } else if (screen == Screen::target) {
      const double s = screen_config.target_size_px;
      const double cx = std::lround(target_x), cy = std::lround(target_y);
      fill_screen_rect(v, cx - std::floor(s / 2), cy - std::floor(s / 2), s, s, 0);
      fill_screen_rect(v, cx - std::floor(s / 4), cy - std::floor(s / 4), s / 2, s / 2, 1);
    }
  }

  bool track_lost() const { return !trail.empty() && !trail.back().valid(); }

  void draw_gaze(const View& v) {
    if (trail.empty()) return;
    const TimeUs newest = trail.back().device_time_us;
    const double span = config.trail_s * 1e6;
    for (const auto& s : trail) {
      if (!s.valid()) continue;
      // Older samples darker: 35 % brightness at the far end of the trail.
      const double age = span > 0 ? double(newest - s.device_time_us) / span : 0;
      fill_marker(v, s.x_px, s.y_px, kTrailPx, MonitorColours::trail,
                  float(1.0 - 0.65 * std::clamp(age, 0.0, 1.0)));
    }
    if (track_lost()) {
      const int t = kLossFramePx, w = v.fb_width, h = v.fb_height;
      const auto* red = MonitorColours::track_lost;
      const int x0 = int(v.left), y0 = int(v.top);
      const int x1 = w - x0, y1 = h - y0;
      fill_rect(v, x0, y0, x1 - x0, t, red);
      fill_rect(v, x0, y1 - t, x1 - x0, t, red);
      fill_rect(v, x0, y0, t, y1 - y0, red);
      fill_rect(v, x1 - t, y0, t, y1 - y0, red);
      return;
    }
    const auto& s = trail.back();
    // A black rim keeps the marker visible on green-ish stimuli.
    fill_marker(v, s.x_px, s.y_px, kMarkerPx + 4, MonitorColours::letterbox);
    fill_marker(v, s.x_px, s.y_px, kMarkerPx, MonitorColours::marker);
  }

  void allocate_cache(const View& v) {
    if (cache_width != v.fb_width || cache_height != v.fb_height || cache_fbo.get() == 0) {
      cache_texture.reset(gl::gen_texture());
      glBindTexture(GL_TEXTURE_2D, cache_texture.get());
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, v.fb_width, v.fb_height, 0, GL_RGBA,
                   GL_UNSIGNED_BYTE, nullptr);
      cache_fbo.reset(gl::gen_framebuffer());
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, cache_fbo.get());
      glFramebufferTexture2D(GL_DRAW_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
                             cache_texture.get(), 0);
      cache_width = v.fb_width;
      cache_height = v.fb_height;
      cache_valid = false;
    }
  }

  void update_cache(const View& v) {
    if (cache_valid && cache_width == v.fb_width && cache_height == v.fb_height) return;
    allocate_cache(v);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, cache_fbo.get());
    glEnable(GL_SCISSOR_TEST);
    draw_screen(v);
    glDisable(GL_SCISSOR_TEST);
    gl::check_error("monitor screen cache");
    cache_valid = true;
  }

  View render() {
    window->make_current();
    const View v = current_view();
    glViewport(0, 0, v.fb_width, v.fb_height);
    glDisable(GL_SCISSOR_TEST);
    update_cache(v);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, cache_fbo.get());
    glBlitFramebuffer(0, 0, v.fb_width, v.fb_height, 0, 0, v.fb_width, v.fb_height,
                      GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glEnable(GL_SCISSOR_TEST);
    draw_gaze(v);
    glDisable(GL_SCISSOR_TEST);
    update_title();
    return v;
  }

  std::string full_title() const {
    std::string t = status.empty() ? config.title : status;
    if (trail.empty()) return t + " | gaze: none yet";
    return t + (track_lost() ? " | TRACK LOST" : " | gaze: tracking");
  }

  void update_title() {
    const std::string t = full_title();
    if (t == shown_title) return;  // each change is an X round trip
    glfwSetWindowTitle(window->handle(), t.c_str());
    shown_title = t;
  }

  void upload() {
    window->make_current();
    texture.reset(gl::gen_texture());
    glBindTexture(GL_TEXTURE_2D, texture.get());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGB,
                 GL_UNSIGNED_BYTE, image.pixels.data());
    fbo.reset(gl::gen_framebuffer());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo.get());
    glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture.get(),
                           0);
    warm_up(current_view());
    gl::check_error("monitor image upload");
    cache_valid = false;
  }

  // The driver does the real work of a new texture at its first use: use it
  // now (a scaled copy, finished) rather than in the first monitor frame
  // after the stimulus onset, where the bench saw a 50-200 ms subject frame.
  void warm_up(const View& v) {
    allocate_cache(v);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, cache_fbo.get());
    glDisable(GL_SCISSOR_TEST);
    glBlitFramebuffer(0, 0, image.width, image.height, 0, 0, v.fb_width, v.fb_height,
                      GL_COLOR_BUFFER_BIT, GL_LINEAR);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glFinish();
  }
};

GazeMonitor::GazeMonitor(const MonitorConfig& config, const PresenterConfig& screen)
    : impl_(std::make_unique<Impl>(config, screen)) {}

GazeMonitor::~GazeMonitor() = default;

void GazeMonitor::set_image(const Image& image) {
  if (image.channels != 1 && image.channels != 3)
    throw RunError("monitor: image must be gray or RGB");
  Image rgb(image.width, image.height, 3);
  for (std::size_t i = 0, n = std::size_t(image.width) * image.height; i < n; ++i) {
    for (int c = 0; c < 3; ++c)
      rgb.pixels[3 * i + c] = image.pixels[i * image.channels + (image.channels == 3 ? c : 0)];
  }
  impl_->image = std::move(rgb);
  impl_->upload();
}

void GazeMonitor::set_regions(const Image& mask) {
  Image& image = impl_->image;
  if (mask.width != image.width || mask.height != image.height || mask.channels != 1) {
    throw InputError("monitor: ROI mask is " + std::to_string(mask.width) + "x" +
                     std::to_string(mask.height) + "x" + std::to_string(mask.channels) +
                     ", the image is " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + " (a gray mask of the same size is needed)");
  }
  const auto edge = outline_of(mask);
  for (std::size_t i = 0; i < edge.size(); ++i) {
    if (!edge[i]) continue;
    for (int c = 0; c < 3; ++c) image.pixels[3 * i + c] = MonitorColours::roi[c];
  }
  impl_->upload();
}

void GazeMonitor::set_screen(Screen screen, double target_x_px, double target_y_px) {
  if (screen == impl_->screen && target_x_px == impl_->target_x && target_y_px == impl_->target_y)
    return;
  impl_->cache_valid = false;
  impl_->screen = screen;
  impl_->target_x = target_x_px;
  impl_->target_y = target_y_px;
}

void GazeMonitor::add_gaze(const GazeSample& sample) {
  auto& trail = impl_->trail;
  trail.push_back(sample);
  const auto keep_from = sample.device_time_us - TimeUs(std::llround(impl_->config.trail_s * 1e6));
  while (trail.front().device_time_us < keep_from) trail.pop_front();
}

void GazeMonitor::set_status(const std::string& line) {
  impl_->status = line;
}

bool GazeMonitor::after_subject_flip(Clock& clock, TimeUs next_flip_due_us,
                                     double subject_period_us) {
  Impl& m = *impl_;
  const TimeUs now_us = clock.now_us();
  if (m.hidden) return false;
  if (glfwWindowShouldClose(m.window->handle())) {
    glfwHideWindow(m.window->handle());
    m.hidden = true;
    return false;
  }
  // 1 ms of slack absorbs the rounding and jitter of flip times, so a 60 Hz
  // subject gives a 30 Hz monitor every other flip, not every third.
  const double period_us = m.config.rate_hz > 0 ? 1e6 / m.config.rate_hz : 0;
  if (m.drawn > 0 && double(now_us - m.last_draw_us) + 1000 < period_us) return false;
  // Finish half a period before the subject's next flip is due, or wait (a
  // quarter period left more late subject frames in stimulus_bench --presenter).
  const double latest_end = double(next_flip_due_us) - subject_period_us / 2;
  if (double(now_us) + m.cost_us > latest_end) {
    ++m.skipped;
    m.cost_us *= 0.97;  // so a one-off slow frame does not stop the monitor for good
    return false;
  }
  m.render();
  glfwSwapBuffers(m.window->handle());
  // The running maximum rises at once and decays slowly.
  const auto took = double(clock.now_us() - now_us);
  m.cost_us = std::max(took, 0.9 * m.cost_us + 0.1 * took);
  m.last_draw_us = now_us;
  ++m.drawn;
  return true;
}

Image GazeMonitor::capture() {
  const View v = impl_->render();
  Image out(v.fb_width, v.fb_height, 3);
  std::vector<std::uint8_t> rows(out.pixels.size());
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, v.fb_width, v.fb_height, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
  gl::check_error("monitor capture");
  // GL row 0 is the bottom row.
  const std::size_t stride = std::size_t(v.fb_width) * 3;
  for (int y = 0; y < v.fb_height; ++y) {
    std::copy_n(rows.begin() + std::ptrdiff_t(stride * (v.fb_height - 1 - y)), stride,
                out.pixels.begin() + std::ptrdiff_t(stride * y));
  }
  return out;
}

void GazeMonitor::to_window(double x_px, double y_px, double& wx, double& wy) const {
  const View v = impl_->current_view();
  wx = v.left + x_px * v.scale;
  wy = v.top + y_px * v.scale;
}

std::string GazeMonitor::title() const {
  return impl_->full_title();
}

std::int64_t GazeMonitor::frames_drawn() const {
  return impl_->drawn;
}

std::int64_t GazeMonitor::frames_skipped() const {
  return impl_->skipped;
}

double GazeMonitor::draw_cost_us() const {
  return impl_->cost_us;
}

}  // namespace persuade::stimulus
