#include "persuade/stimulus/presenter.hpp"

#include "gl.hpp"
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#define GLFW_EXPOSE_NATIVE_X11
#include <GLFW/glfw3native.h>
#include <X11/Xlib.h>
#include <X11/Xutil.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "glfw_window.hpp"
#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/stimulus/gaze_monitor.hpp"

namespace persuade::stimulus {
namespace {

const char* screen_name(Screen s) {
  switch (s) {
    case Screen::blank:
      return "blank";
    case Screen::fixation:
      return "fixation";
    case Screen::stimulus:
      return "stimulus";
    case Screen::target:
      return "target";
  }
  return "blank";
}

const char* event_name(PresenterEventKind k) {
  switch (k) {
    case PresenterEventKind::fixation_onset:
      return "fixation_onset";
    case PresenterEventKind::click:
      return "click";
    case PresenterEventKind::stimulus_onset:
      return "stimulus_onset";
    case PresenterEventKind::stimulus_offset:
      return "stimulus_offset";
    case PresenterEventKind::target_onset:
      return "target_onset";
    case PresenterEventKind::frames_dropped:
      return "frames_dropped";
    case PresenterEventKind::aborted:
      return "aborted";
  }
  return "event";
}

bool swap_control_available() {
  for (const char* name : {"GLX_EXT_swap_control", "GLX_SGI_swap_control", "GLX_MESA_swap_control",
                           "WGL_EXT_swap_control"}) {
    if (glfwExtensionSupported(name) == GLFW_TRUE) return true;
  }
  return false;
}

}  // namespace

int dropped_frames_for_interval(double interval_us, double period_us) {
  if (!(period_us > 0) || !(interval_us > 1.5 * period_us)) return 0;
  return int(std::lround(interval_us / period_us)) - 1;
}

Message PresenterEvent::to_message() const {
  std::ostringstream os;
  os << event_name(kind);
  if (trial >= 0) os << " trial=" << trial;
  if (std::isfinite(x_px)) os << " x=" << x_px << " y=" << y_px;
  if (!detail.empty()) os << ' ' << detail;
  return Message{time_us, time_us, os.str()};
}

std::string format_frames_log(const std::vector<FrameRecord>& frames) {
  std::ostringstream os;
  os << "frame\tflip_us\tinterval_us\tbefore_swap_us\tafter_swap_us\tdeadline_us\tdropped_before\t"
        "screen\ttrial\tphotodiode\n";
  for (const auto& f : frames) {
    os << f.frame << '\t' << f.flip_us << '\t' << f.interval_us << '\t' << f.before_swap_us << '\t'
       << f.after_swap_us << '\t' << f.deadline_us << '\t' << f.dropped_before << '\t'
       << screen_name(f.screen) << '\t' << f.trial << '\t' << f.photodiode_code << '\n';
  }
  return os.str();
}

struct Presenter::Impl {
  PresenterConfig config;
  Clock& clock;
  PresenterSink* sink;
  GazeMonitor* monitor = nullptr;
  std::unique_ptr<GlfwWindow> window;
  PresenterTiming timing;
  std::vector<FrameRecord> frames;
  int total_dropped = 0;
  TimeUs grid_origin_us = 0;  // pacing grid: origin + k * period
  std::int64_t grid_index = 0;
  TimeUs pending_stall_us = 0;

  Screen screen = Screen::blank;
  int current_trial = -1;
  double target_x = 0, target_y = 0;
  gl::Texture image_texture;
  gl::Framebuffer image_fbo;
  int image_width = 0, image_height = 0;

  std::vector<Click> clicks;  // queued by callbacks
  bool abort_requested = false;
  bool cursor_visible = false;
  bool finished = false;
  bool content_changed = true;  // since the last drawn frame (redraw_only_on_change)

  Impl(const PresenterConfig& c, Clock& k, PresenterSink* s) : config(c), clock(k), sink(s) {
    if (config.virtual_photodiode) config.photodiode = true;
    WindowRequest request;
    request.width = config.width_px;
    request.height = config.height_px;
    request.visible = true;
    request.fullscreen = config.fullscreen;
    request.decorated = false;
    request.title = "persuade presenter";
    window = std::make_unique<GlfwWindow>(request);
    GLFWwindow* w = window->handle();
    if (!config.fullscreen) glfwSetWindowPos(w, 0, 0);
    glfwSetWindowUserPointer(w, this);
    glfwSetMouseButtonCallback(w, [](GLFWwindow* win, int button, int action, int) {
      if (action != GLFW_PRESS) return;
      auto* self = static_cast<Impl*>(glfwGetWindowUserPointer(win));
      double x = 0, y = 0;
      glfwGetCursorPos(win, &x, &y);
      const char* names[] = {"left", "right", "middle"};
      self->clicks.push_back({self->clock.now_us(), x, y,
                              std::string("button=") + (button < 3 ? names[button] : "other")});
    });
    glfwSetKeyCallback(w, [](GLFWwindow* win, int key, int, int action, int) {
      if (action != GLFW_PRESS) return;
      auto* self = static_cast<Impl*>(glfwGetWindowUserPointer(win));
      if (key == GLFW_KEY_ESCAPE) {
        self->abort_requested = true;
        return;
      }
      double x = 0, y = 0;
      glfwGetCursorPos(win, &x, &y);
      self->clicks.push_back({self->clock.now_us(), x, y, "key=" + std::to_string(key)});
    });
    set_cursor(false);
    decide_timing();
  }

  void decide_timing() {
    timing.refresh_hz = window->monitor_refresh_hz();
    const bool extension = swap_control_available();
    if (config.allow_vsync && extension && timing.refresh_hz > 0) {
      timing.vsync = true;
      timing.period_us = 1e6 / timing.refresh_hz;
      timing.reason = "swap control extension present and monitor reports " +
                      std::to_string(int(timing.refresh_hz)) + " Hz";
      glfwSwapInterval(1);
    } else {
      timing.vsync = false;
      const double hz = timing.refresh_hz > 0 ? timing.refresh_hz : config.fallback_refresh_hz;
      timing.period_us = 1e6 / hz;
      timing.reason = !config.allow_vsync ? "vsync disabled by configuration"
                      : !extension        ? "no swap control extension"
                                          : "monitor reports no refresh rate";
      timing.reason += "; absolute-deadline pacing at " + std::to_string(hz) + " Hz";
      glfwSwapInterval(0);
    }
  }

  void set_cursor(bool visible) {
    cursor_visible = visible;
    glfwSetInputMode(window->handle(), GLFW_CURSOR,
                     visible ? GLFW_CURSOR_NORMAL : GLFW_CURSOR_HIDDEN);
  }

  void emit(PresenterEventKind kind, TimeUs t, double x = kNaN, double y = kNaN,
            std::string detail = {}) {
    if (sink == nullptr) return;
    PresenterEvent e;
    e.kind = kind;
    e.time_us = t;
    e.trial = current_trial;
    e.x_px = x;
    e.y_px = y;
    e.detail = std::move(detail);
    sink->on_event(e);
  }

  void fill_rect(int x, int y_top, int w, int h, float r, float g, float b) {
    glScissor(x, config.height_px - y_top - h, w, h);
    glClearColor(r, g, b, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
  }

  void photodiode_rect(int& x, int& y_top) const {
    const int s = config.photodiode_size_px;
    const bool right = config.photodiode_corner == Corner::top_right ||
                       config.photodiode_corner == Corner::bottom_right;
    const bool bottom = config.photodiode_corner == Corner::bottom_left ||
                        config.photodiode_corner == Corner::bottom_right;
    x = right ? config.width_px - s : 0;
    y_top = bottom ? config.height_px - s : 0;
  }

  void draw(std::int64_t frame_number) {
    window->make_current();
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    glViewport(0, 0, config.width_px, config.height_px);
    glDisable(GL_SCISSOR_TEST);
    const auto gray = float(std::clamp(config.background_gray, 0.0, 1.0));
    glClearColor(gray, gray, gray, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    if (screen == Screen::stimulus && image_width > 0) {
      const int x0 = (config.width_px - image_width) / 2;
      const int top = (config.height_px - image_height) / 2;
      glBindFramebuffer(GL_READ_FRAMEBUFFER, image_fbo.get());
      // Texture row 0 is the image's top row: flip while copying.
      glBlitFramebuffer(0, 0, image_width, image_height, x0, config.height_px - top,
                        x0 + image_width, config.height_px - top - image_height,
                        GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glEnable(GL_SCISSOR_TEST);
    if (screen == Screen::fixation) {
      const int len = config.fixation_size_px, t = config.fixation_thickness_px;
      const int cx = config.width_px / 2, cy = config.height_px / 2;
      fill_rect(cx - len / 2, cy - t / 2, len, t, 0, 0, 0);
      fill_rect(cx - t / 2, cy - len / 2, t, len, 0, 0, 0);
    } else if (screen == Screen::target) {
      const int s = config.target_size_px;
      const int cx = int(std::lround(target_x)), cy = int(std::lround(target_y));
      fill_rect(cx - s / 2, cy - s / 2, s, s, 0, 0, 0);
      fill_rect(cx - s / 4, cy - s / 4, s / 2, s / 2, 1, 1, 1);
      fill_rect(cx - 1, cy - 1, 2, 2, 0, 0, 0);
    }
    if (config.photodiode) {
      int x = 0, y = 0;
      photodiode_rect(x, y);
      const auto code = std::uint32_t(frame_number) & 0xFFFFFFu;
      fill_rect(x, y, config.photodiode_size_px, config.photodiode_size_px,
                float(code & 255u) / 255.0f, float((code >> 8) & 255u) / 255.0f,
                float((code >> 16) & 255u) / 255.0f);
    }
    glDisable(GL_SCISSOR_TEST);
  }

  std::int64_t read_photodiode() const {
    Display* display = glfwGetX11Display();
    const Window xwindow = glfwGetX11Window(window->handle());
    if (display == nullptr || xwindow == 0) return -1;
    int x = 0, y = 0;
    photodiode_rect(x, y);
    const int s = config.photodiode_size_px;
    XImage* image = XGetImage(display, xwindow, x + s / 2, y + s / 2, 1, 1, AllPlanes, ZPixmap);
    if (image == nullptr) return -1;
    const unsigned long pixel = XGetPixel(image, 0, 0);
    const auto channel = [&](unsigned long mask) {
      if (mask == 0) return 0ul;
      int shift = 0;
      while (((mask >> shift) & 1ul) == 0) ++shift;
      return (pixel & mask) >> shift;
    };
    const unsigned long r = channel(image->red_mask), g = channel(image->green_mask),
                        b = channel(image->blue_mask);
    XDestroyImage(image);
    return std::int64_t(r | (g << 8) | (b << 16));
  }

  FrameRecord flip() {
    const std::int64_t frame_number = std::int64_t(frames.size());
    const bool redraw = !config.redraw_only_on_change || config.photodiode || content_changed;
    content_changed = false;
    if (redraw) draw(frame_number);
    if (pending_stall_us > 0) {
      clock.sleep_until_us(clock.now_us() + pending_stall_us);
      pending_stall_us = 0;
    }
    FrameRecord record;
    record.frame = frame_number;
    record.screen = screen;
    record.trial = current_trial;
    if (!timing.vsync) {
      const TimeUs now = clock.now_us();
      const auto period = timing.period_us;
      if (frames.empty()) {
        grid_origin_us = now;
        grid_index = 0;
      } else {
        ++grid_index;
        // Late: skip to the next deadline that is still in the future.
        const double behind = double(now - grid_origin_us) / period;
        if (double(grid_index) < behind) grid_index = std::int64_t(std::ceil(behind));
      }
      record.deadline_us = grid_origin_us + TimeUs(std::llround(double(grid_index) * period));
      clock.sleep_until_us(record.deadline_us);
    }
    record.before_swap_us = clock.now_us();
    if (redraw) glfwSwapBuffers(window->handle());
    record.after_swap_us = clock.now_us();
    if (redraw) glFinish();
    record.flip_us = clock.now_us();
    if (config.virtual_photodiode) record.photodiode_code = read_photodiode();
    update_monitor(record);
    if (!frames.empty()) {
      record.interval_us = record.flip_us - frames.back().flip_us;
      record.dropped_before =
          dropped_frames_for_interval(double(record.interval_us), timing.period_us);
    }
    total_dropped += record.dropped_before;
    frames.push_back(record);
    if (sink != nullptr) sink->on_frame(record);
    if (record.dropped_before > 0) {
      emit(PresenterEventKind::frames_dropped, record.flip_us, kNaN, kNaN,
           "dropped=" + std::to_string(record.dropped_before));
    }
    glfwPollEvents();
    if (glfwWindowShouldClose(window->handle())) abort_requested = true;
    return record;
  }

  // After the subject's flip is on screen and timestamped, never before.
  void update_monitor(const FrameRecord& record) {
    if (monitor == nullptr) return;
    monitor->set_screen(screen, target_x, target_y);
    // Paced: the next grid deadline; with vsync, one period after this flip.
    const double next_due = timing.vsync ? double(record.flip_us) + timing.period_us
                                         : double(grid_origin_us) +
                                               double(grid_index + 1) * timing.period_us;
    if (monitor->after_subject_flip(clock, TimeUs(std::llround(next_due)), timing.period_us))
      window->make_current();
  }

  std::optional<Click> step() {
    flip();
    if (clicks.empty()) return std::nullopt;
    Click c = clicks.front();
    clicks.erase(clicks.begin());
    emit(PresenterEventKind::click, c.time_us, c.x_px, c.y_px, c.source);
    return c;
  }

  void upload_image(const Image& image) {
    window->make_current();
    if (image.channels != 1 && image.channels != 3)
      throw RunError("presenter: image must be gray or RGB");
    image_texture.reset(gl::gen_texture());
    glBindTexture(GL_TEXTURE_2D, image_texture.get());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    std::vector<std::uint8_t> rgb;
    const std::uint8_t* data = image.pixels.data();
    if (image.channels == 1) {
      rgb.resize(image.pixels.size() * 3);
      for (std::size_t i = 0; i < image.pixels.size(); ++i)
        rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = image.pixels[i];
      data = rgb.data();
    }
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                 data);
    image_fbo.reset(gl::gen_framebuffer());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, image_fbo.get());
    glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
                           image_texture.get(), 0);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    image_width = image.width;
    image_height = image.height;
    gl::check_error("presenter image upload");
    if (monitor != nullptr) {
      monitor->set_image(image);
      window->make_current();
    }
  }

  int dropped_since(std::size_t first_frame) const {
    int sum = 0;
    for (std::size_t i = first_frame; i < frames.size(); ++i) sum += frames[i].dropped_before;
    return sum;
  }

  void finish() {
    if (finished) return;
    finished = true;
    if (!config.frames_log.empty())
      write_file_atomically(config.frames_log, format_frames_log(frames));
  }
};

Presenter::Presenter(const PresenterConfig& config, Clock& clock, PresenterSink* sink)
    : impl_(std::make_unique<Impl>(config, clock, sink)) {}

Presenter::~Presenter() {
  try {
    impl_->finish();
  } catch (...) {
    // Destructors must not throw; finish() reports the error to callers who want it.
  }
}

void Presenter::show_blank() {
  impl_->content_changed = true;
  impl_->screen = Screen::blank;
}
void Presenter::show_fixation() {
  impl_->content_changed = true;
  impl_->screen = Screen::fixation;
}
void Presenter::show_image(const Image& image) {
  impl_->upload_image(image);
  impl_->content_changed = true;
  impl_->screen = Screen::stimulus;
}
void Presenter::show_target(double x_px, double y_px) {
  impl_->content_changed = true;
  impl_->screen = Screen::target;
  impl_->target_x = x_px;
  impl_->target_y = y_px;
}
void Presenter::set_cursor_visible(bool visible) {
  impl_->set_cursor(visible);
}
std::optional<Click> Presenter::step() {
  const Screen before = impl_->frames.empty() ? Screen::blank : impl_->frames.back().screen;
  const bool first = impl_->frames.empty();
  auto click = impl_->step();
  const FrameRecord& f = impl_->frames.back();
  if (f.screen == Screen::target && (first || before != Screen::target)) {
    impl_->emit(PresenterEventKind::target_onset, f.flip_us, impl_->target_x, impl_->target_y);
  }
  return click;
}
std::optional<Click> Presenter::wait_for_click(std::optional<double> timeout_s) {
  const TimeUs start = impl_->clock.now_us();
  while (!impl_->abort_requested) {
    if (auto click = step()) return click;
    if (timeout_s && double(impl_->clock.now_us() - start) >= *timeout_s * 1e6) break;
  }
  return std::nullopt;
}
bool Presenter::aborted() const {
  return impl_->abort_requested;
}
void Presenter::attach_monitor(GazeMonitor* monitor) {
  impl_->monitor = monitor;
}
void Presenter::inject_stall_us(TimeUs stall_us) {
  impl_->pending_stall_us = stall_us;
}
PresenterTiming Presenter::timing() const {
  return impl_->timing;
}
const std::vector<FrameRecord>& Presenter::frames() const {
  return impl_->frames;
}
int Presenter::total_dropped_frames() const {
  return impl_->total_dropped;
}
void Presenter::finish() {
  impl_->finish();
}

TrialResult Presenter::run_trial(const Trial& trial) {
  Impl& p = *impl_;
  TrialResult result;
  p.current_trial = trial.index;
  const std::size_t first_frame = p.frames.size();
  const auto abort = [&](std::string why = {}) {
    result.aborted = true;
    result.dropped_frames = p.dropped_since(first_frame);
    p.emit(PresenterEventKind::aborted, p.clock.now_us(), kNaN, kNaN, std::move(why));
    p.current_trial = -1;
    return result;
  };
  p.clicks.clear();
  p.screen = Screen::fixation;
  result.fixation_onset_us = p.flip().flip_us;
  p.emit(PresenterEventKind::fixation_onset, result.fixation_onset_us);
  std::optional<Click> click;
  while (!click) {
    if (p.abort_requested) return abort();
    if (trial.click_timeout_s &&
        double(p.clock.now_us() - result.fixation_onset_us) >= *trial.click_timeout_s * 1e6) {
      return abort("click timeout");
    }
    if (!p.clicks.empty()) {
      click = p.clicks.front();
      p.clicks.erase(p.clicks.begin());
      p.emit(PresenterEventKind::click, click->time_us, click->x_px, click->y_px, click->source);
      break;
    }
    click = p.step();
  }
  result.click_us = click->time_us;
  if (trial.image != nullptr) p.upload_image(*trial.image);
  p.screen = trial.image != nullptr ? Screen::stimulus : Screen::blank;
  result.stimulus_onset_us = p.flip().flip_us;
  p.emit(PresenterEventKind::stimulus_onset, result.stimulus_onset_us, kNaN, kNaN,
         trial.label.empty() ? std::string() : "image=" + trial.label);
  result.stimulus_frames = 1;
  const TimeUs offset_due = result.stimulus_onset_us + TimeUs(std::llround(trial.duration_s * 1e6));
  // Paced: the offset is the flip whose deadline is round(duration / period)
  // grid steps after the onset's (exact, whatever the swap latencies). With
  // vsync: the last stimulus frame is the one whose successor reaches the offset.
  const std::int64_t onset_grid = p.grid_index;
  const auto periods = std::int64_t(std::llround(trial.duration_s * 1e6 / p.timing.period_us));
  const auto more_stimulus_frames = [&]() {
    if (!p.timing.vsync) return p.grid_index + 1 < onset_grid + periods;
    return double(p.frames.back().flip_us) + 1.5 * p.timing.period_us < double(offset_due);
  };
  while (more_stimulus_frames()) {
    if (p.abort_requested) return abort();
    p.flip();
    ++result.stimulus_frames;
  }
  p.screen = Screen::blank;
  result.stimulus_offset_us = p.flip().flip_us;
  p.emit(PresenterEventKind::stimulus_offset, result.stimulus_offset_us);
  const TimeUs blank_end = result.stimulus_offset_us + TimeUs(std::llround(trial.blank_s * 1e6));
  while (p.frames.back().flip_us + TimeUs(p.timing.period_us / 2) < blank_end) {
    if (p.abort_requested) return abort();
    p.flip();
  }
  p.clicks.clear();
  result.dropped_frames = p.dropped_since(first_frame);
  p.current_trial = -1;
  return result;
}

}  // namespace persuade::stimulus
