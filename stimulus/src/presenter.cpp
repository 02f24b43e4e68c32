#include "persuade/stimulus/presenter.hpp"

// The frame logic both presenter backends share: what each screen shows,
// pacing, flip timestamps, dropped frames, events and the frames log. What
// differs per backend (context, swap, input, read-back) is a PresenterSurface.
#include "gl.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"
#include "persuade/stimulus/gaze_monitor.hpp"
#include "persuade/stimulus/surface_markers.hpp"
#include "presenter_surface.hpp"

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

}  // namespace

PresenterBackend parse_presenter_backend(std::string_view name) {
  if (name == "window") return PresenterBackend::window;
  if (name == "headless") return PresenterBackend::headless;
  std::string message =
      "unknown presenter '" + std::string(name) + "' (expected window or headless";
  const std::string hint = text::nearest(name, {"window", "headless"});
  if (!hint.empty()) message += "; did you mean '" + hint + "'?";
  throw InputError(message + ")");
}

std::string_view to_string(PresenterBackend backend) {
  return backend == PresenterBackend::window ? "window" : "headless";
}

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

namespace {

class FramePresenter final : public Presenter {
 public:
  FramePresenter(PresenterBackend backend, const PresenterConfig& c, Clock& k, PresenterSink* s)
      : backend_(backend), config(c), clock(k), sink(s) {
    if (config.virtual_photodiode) config.photodiode = true;
    if (config.surface_markers) {
      if (config.surface_marker_cell_px < 1)
        throw InputError("presenter: surface_marker_cell_px must be positive");
      markers = surface_marker_layout(config.width_px, config.height_px,
                                      config.surface_marker_cell_px);
      for (const auto& m : markers) marker_cells.push_back(surface_marker_cells(m.id));
    }
    surface = backend == PresenterBackend::window ? open_glfw_surface(config, clock, input)
                                                  : open_headless_surface(config);
    set_cursor(false);
    decide_timing();
  }
  ~FramePresenter() override {
    try {
      finish();
    } catch (...) {
      // Destructors must not throw; finish() reports the error to callers who want it.
    }
    try {
      surface->make_current();  // the image texture belongs to this context
    } catch (...) {
      // As above: the texture then goes with the context.
    }
  }

  TrialResult run_trial(const Trial& trial) override;

  void show_blank() override {
    content_changed = true;
    screen = Screen::blank;
  }
  void show_fixation() override {
    content_changed = true;
    screen = Screen::fixation;
  }
  void show_image(const Image& image) override {
    upload_image(image);
    content_changed = true;
    screen = Screen::stimulus;
  }
  void show_target(double x_px, double y_px) override {
    content_changed = true;
    screen = Screen::target;
    target_x = x_px;
    target_y = y_px;
  }
  void set_cursor_visible(bool visible) override { set_cursor(visible); }
  std::optional<Click> step() override {
    const Screen before = frames_.empty() ? Screen::blank : frames_.back().screen;
    const bool first = frames_.empty();
    auto click = step_frame();
    const FrameRecord& f = frames_.back();
    if (f.screen == Screen::target && (first || before != Screen::target)) {
      emit(PresenterEventKind::target_onset, f.flip_us, target_x, target_y);
    }
    return click;
  }
  std::optional<Click> wait_for_click(std::optional<double> timeout_s) override {
    const TimeUs start = clock.now_us();
    while (!input.abort_requested) {
      if (auto click = step()) return click;
      if (timeout_s && double(clock.now_us() - start) >= *timeout_s * 1e6) break;
    }
    return std::nullopt;
  }
  void post_click(Click click) override {
    click.time_us = clock.now_us();
    input.clicks.push_back(std::move(click));
  }
  bool aborted() const override { return input.abort_requested; }
  void attach_monitor(GazeMonitor* m) override { monitor = m; }
  void inject_stall_us(TimeUs stall_us) override { pending_stall_us = stall_us; }
  PresenterBackend backend() const override { return backend_; }
  PresenterTiming timing() const override { return timing_; }
  const std::vector<FrameRecord>& frames() const override { return frames_; }
  int total_dropped_frames() const override { return total_dropped; }
  void finish() override {
    if (finished) return;
    finished = true;
    if (!config.frames_log.empty())
      write_file_atomically(config.frames_log, format_frames_log(frames_));
  }

 private:
  PresenterBackend backend_;
  PresenterConfig config;
  std::vector<SurfaceMarkerPlacement> markers;  // with config.surface_markers
  std::vector<std::array<std::uint8_t, kSurfaceMarkerCells * kSurfaceMarkerCells>> marker_cells;
  Clock& clock;
  PresenterSink* sink;
  GazeMonitor* monitor = nullptr;
  PresenterInput input;  // filled by the surface's poll_events() and post_click()
  std::unique_ptr<PresenterSurface> surface;
  PresenterTiming timing_;
  std::vector<FrameRecord> frames_;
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

  bool cursor_visible = false;
  bool finished = false;
  bool content_changed = true;  // since the last drawn frame (redraw_only_on_change)

  void decide_timing() {
    timing_.refresh_hz = surface->refresh_hz();
    const std::string no_vsync = surface->no_vsync_reason();
    if (config.allow_vsync && no_vsync.empty() && timing_.refresh_hz > 0) {
      timing_.vsync = true;
      timing_.period_us = 1e6 / timing_.refresh_hz;
      timing_.reason = "swap control extension present and monitor reports " +
                       std::to_string(int(timing_.refresh_hz)) + " Hz";
      surface->set_swap_interval(1);
    } else {
      timing_.vsync = false;
      const double hz = timing_.refresh_hz > 0 ? timing_.refresh_hz : config.fallback_refresh_hz;
      timing_.period_us = 1e6 / hz;
      timing_.reason = !config.allow_vsync ? "vsync disabled by configuration"
                       : !no_vsync.empty() ? no_vsync
                                           : "monitor reports no refresh rate";
      timing_.reason += "; absolute-deadline pacing at " + std::to_string(hz) + " Hz";
      surface->set_swap_interval(0);
    }
  }

  void set_cursor(bool visible) {
    cursor_visible = visible;
    surface->set_cursor_visible(visible);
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

  // Each marker: its white quiet zone, then its black cells.
  void draw_surface_markers() {
    const int cell = config.surface_marker_cell_px;
    for (const SurfaceMarkerPlacement& m : markers) {
      fill_rect(m.x_px - cell, m.y_top_px - cell, m.side_px + 2 * cell, m.side_px + 2 * cell, 1,
                1, 1);
      const auto& cells = marker_cells[static_cast<std::size_t>(m.id)];
      for (int r = 0; r < kSurfaceMarkerCells; ++r) {
        for (int c = 0; c < kSurfaceMarkerCells; ++c) {
          if (cells[static_cast<std::size_t>(r * kSurfaceMarkerCells + c)] == 0)
            fill_rect(m.x_px + c * cell, m.y_top_px + r * cell, cell, cell, 0, 0, 0);
        }
      }
    }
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
    surface->make_current();
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, surface->draw_framebuffer());
    glViewport(0, 0, config.width_px, config.height_px);
    glDisable(GL_SCISSOR_TEST);
    const auto gray = float(std::clamp(config.background_gray, 0.0, 1.0));
    glClearColor(gray, gray, gray, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    if (screen == Screen::stimulus && image_width > 0) {
      const ScreenRect r = stimulus_rect(config, image_width, image_height);
      // Truncated as the integer halving of the centred case always was.
      const int x0 = static_cast<int>(r.x_px), top = static_cast<int>(r.y_px);
      const int dw = static_cast<int>(r.width_px), dh = static_cast<int>(r.height_px);
      const bool scaled = dw != image_width || dh != image_height;
      glBindFramebuffer(GL_READ_FRAMEBUFFER, image_fbo.get());
      // Texture row 0 is the image's top row: flip while copying.
      glBlitFramebuffer(0, 0, image_width, image_height, x0, config.height_px - top, x0 + dw,
                        config.height_px - top - dh, GL_COLOR_BUFFER_BIT,
                        scaled ? GL_LINEAR : GL_NEAREST);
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
    if (config.surface_markers) draw_surface_markers();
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

  std::int64_t read_photodiode() {
    int x = 0, y = 0;
    photodiode_rect(x, y);
    const int s = config.photodiode_size_px;
    return surface->read_screen_pixel(x + s / 2, y + s / 2);
  }

  FrameRecord flip() {
    const std::int64_t frame_number = std::int64_t(frames_.size());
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
    if (!timing_.vsync) {
      const TimeUs now = clock.now_us();
      const auto period = timing_.period_us;
      if (frames_.empty()) {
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
    if (redraw) surface->swap();
    record.after_swap_us = clock.now_us();
    if (redraw) glFinish();
    record.flip_us = clock.now_us();
    if (config.virtual_photodiode) record.photodiode_code = read_photodiode();
    update_monitor(record);
    if (!frames_.empty()) {
      record.interval_us = record.flip_us - frames_.back().flip_us;
      record.dropped_before =
          dropped_frames_for_interval(double(record.interval_us), timing_.period_us);
    }
    total_dropped += record.dropped_before;
    frames_.push_back(record);
    if (sink != nullptr) sink->on_frame(record);
    if (record.dropped_before > 0) {
      emit(PresenterEventKind::frames_dropped, record.flip_us, kNaN, kNaN,
           "dropped=" + std::to_string(record.dropped_before));
    }
    surface->poll_events();
    return record;
  }

  // After the subject's flip is on screen and timestamped, never before.
  void update_monitor(const FrameRecord& record) {
    if (monitor == nullptr) return;
    monitor->set_screen(screen, target_x, target_y);
    // Paced: the next grid deadline; with vsync, one period after this flip.
    const double next_due =
        timing_.vsync ? double(record.flip_us) + timing_.period_us
                      : double(grid_origin_us) + double(grid_index + 1) * timing_.period_us;
    if (monitor->after_subject_flip(clock, TimeUs(std::llround(next_due)), timing_.period_us))
      surface->make_current();
  }

  std::optional<Click> take_click() {
    if (input.clicks.empty()) return std::nullopt;
    Click c = input.clicks.front();
    input.clicks.erase(input.clicks.begin());
    emit(PresenterEventKind::click, c.time_us, c.x_px, c.y_px, c.source);
    return c;
  }

  std::optional<Click> step_frame() {
    flip();
    return take_click();
  }

  void upload_image(const Image& image) {
    surface->make_current();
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
      surface->make_current();
    }
  }

  int dropped_since(std::size_t first_frame) const {
    int sum = 0;
    for (std::size_t i = first_frame; i < frames_.size(); ++i) sum += frames_[i].dropped_before;
    return sum;
  }
};

TrialResult FramePresenter::run_trial(const Trial& trial) {
  TrialResult result;
  current_trial = trial.index;
  const std::size_t first_frame = frames_.size();
  const auto abort = [&](std::string why = {}) {
    result.aborted = true;
    result.dropped_frames = dropped_since(first_frame);
    emit(PresenterEventKind::aborted, clock.now_us(), kNaN, kNaN, std::move(why));
    current_trial = -1;
    return result;
  };
  input.clicks.clear();
  screen = Screen::fixation;
  result.fixation_onset_us = flip().flip_us;
  emit(PresenterEventKind::fixation_onset, result.fixation_onset_us);
  std::optional<Click> click;
  while (!click) {
    if (input.abort_requested) return abort();
    if (trial.click_timeout_s &&
        double(clock.now_us() - result.fixation_onset_us) >= *trial.click_timeout_s * 1e6) {
      return abort("click timeout");
    }
    if ((click = take_click())) break;
    click = step_frame();
  }
  result.click_us = click->time_us;
  if (trial.image != nullptr) upload_image(*trial.image);
  screen = trial.image != nullptr ? Screen::stimulus : Screen::blank;
  result.stimulus_onset_us = flip().flip_us;
  emit(PresenterEventKind::stimulus_onset, result.stimulus_onset_us, kNaN, kNaN,
       trial.label.empty() ? std::string() : "image=" + trial.label);
  result.stimulus_frames = 1;
  const TimeUs offset_due = result.stimulus_onset_us + TimeUs(std::llround(trial.duration_s * 1e6));
  // Paced: the offset is the flip whose deadline is round(duration / period)
  // grid steps after the onset's (exact, whatever the swap latencies). With
  // vsync: the last stimulus frame is the one whose successor reaches the offset.
  const std::int64_t onset_grid = grid_index;
  const auto periods = std::int64_t(std::llround(trial.duration_s * 1e6 / timing_.period_us));
  const auto more_stimulus_frames = [&]() {
    if (!timing_.vsync) return grid_index + 1 < onset_grid + periods;
    return double(frames_.back().flip_us) + 1.5 * timing_.period_us < double(offset_due);
  };
  while (more_stimulus_frames()) {
    if (input.abort_requested) return abort();
    flip();
    ++result.stimulus_frames;
  }
  screen = Screen::blank;
  result.stimulus_offset_us = flip().flip_us;
  emit(PresenterEventKind::stimulus_offset, result.stimulus_offset_us);
  const TimeUs blank_end = result.stimulus_offset_us + TimeUs(std::llround(trial.blank_s * 1e6));
  while (frames_.back().flip_us + TimeUs(timing_.period_us / 2) < blank_end) {
    if (input.abort_requested) return abort();
    flip();
  }
  input.clicks.clear();
  result.dropped_frames = dropped_since(first_frame);
  current_trial = -1;
  return result;
}

}  // namespace

std::unique_ptr<Presenter> open_presenter(PresenterBackend backend, const PresenterConfig& config,
                                          Clock& clock, PresenterSink* sink) {
  return std::make_unique<FramePresenter>(backend, config, clock, sink);
}

}  // namespace persuade::stimulus
