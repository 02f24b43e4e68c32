#pragma once
// The stimulus presenter (paper §6.2): per trial a fixation cross at the
// centre, the subject clicks (mouse button or key), the stimulus for the
// trial duration (5 s by default), then a blank screen. Also draws the
// tracker's calibration/validation targets and waits for clicks on them.
//
// One interface (Presenter), two backends (open_presenter):
//  - window: a GLFW window on an X display, full screen or at (0, 0), with
//    mouse and key input; what real sessions use (glfw_presenter.cpp).
//  - headless: an EGL surfaceless context (Mesa, no X server at all) that
//    draws into offscreen framebuffers and "flips" by exchanging them; its
//    only input is post_click(). For virtual subjects: the demo, simulated
//    sessions, CI (headless_presenter.cpp).
// Both run the same frame logic (presenter.cpp): drawing, pacing, flip
// timestamps, dropped frames, events, the photodiode patch and its read-back.
//
// Timing
// - Every flip is timestamped: before the swap, after the swap and after
//   glFinish() (the flip time reported everywhere), on the injected Clock —
//   the same clock the tracker stamps samples with (host time).
// - Vsync is used when the platform offers it (a GLX/EGL swap-control
//   extension and a monitor that reports a refresh rate). Otherwise frames are
//   paced on an absolute-deadline grid (clock_nanosleep TIMER_ABSTIME through
//   Clock::sleep_until_us) at the monitor's rate, or `fallback_refresh_hz`
//   when it reports 0 Hz (Xvfb) or there is no monitor (headless). The
//   decision is made from the extensions and refresh rate, never from how
//   long a swap takes; timing() reports it.
//   After a stall, pacing resumes at the next grid deadline in the future.
// - A frame interval > 1.5 x period counts round(interval / period) - 1
//   dropped frames; counted per frame, per trial and in total.
// - Click times are the clock reading when the event is processed (events are
//   polled after every flip, so within one frame of the click).
//
// Threads: GLFW requires the main thread; every method must be called from
// the thread that opened the presenter (either backend). Sinks are called
// synchronously from it.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "persuade/core/clock.hpp"
#include "persuade/core/gaze.hpp"
#include "persuade/core/screen.hpp"
#include "persuade/stimulus/image.hpp"

namespace persuade::stimulus {

class GazeMonitor;

enum class Corner { top_left, top_right, bottom_left, bottom_right };

struct PresenterConfig {
  int width_px = 1280;  ///< the protocol's resolution
  int height_px = 1024;
  bool fullscreen = true;           ///< false: an undecorated window at (0, 0)
  double background_gray = 0.5;     ///< fixation and blank screens, [0, 1]
  double fallback_refresh_hz = 60;  ///< pacing rate when the monitor reports 0 Hz
  bool allow_vsync = true;          ///< false forces deadline pacing
  int fixation_size_px = 40;        ///< arm length of the cross, end to end
  int fixation_thickness_px = 4;
  int target_size_px = 24;  ///< calibration target: outer square side
  /// Photodiode patch: a square whose colour encodes the frame number
  /// (R = n & 255, G = (n >> 8) & 255, B = (n >> 16) & 255).
  bool photodiode = false;
  int photodiode_size_px = 40;
  Corner photodiode_corner = Corner::bottom_left;
  /// Reads the photodiode patch back from what is on screen after each flip
  /// ("virtual photodiode", for CI): from the X server (window) or from the
  /// front framebuffer (headless); implies `photodiode`.
  bool virtual_photodiode = false;
  /// Pupil Labs Core: AprilTag markers at the four corners on every screen
  /// (surface_markers.hpp), for Pupil Capture's surface tracker. A
  /// photodiode patch is drawn over its corner's marker: use one or the other.
  bool surface_markers = false;
  int surface_marker_cell_px = 10;   ///< a marker is 8 cells square, 10 with its white zone
  std::filesystem::path frames_log;  ///< one TSV line per flip, written by finish()
  /// Fast (virtual-subject) mode: a flip whose screen content is unchanged
  /// since the last drawn frame skips drawing, the swap and glFinish (the
  /// frame is still paced, timestamped and reported). Never with a
  /// photodiode, whose patch changes every frame.
  bool redraw_only_on_change = false;
};

enum class Screen { blank, fixation, stimulus, target };

/// Where the presenter draws an image_width x image_height stimulus: centred
/// at its own size, or, when the surface markers are on and the centred
/// image would cover a marker's corner square (10 cells, the marker with
/// its white zone), scaled down uniformly, centred, to whole pixels, just
/// enough to leave those squares free (a 1280 x 1024 image on a 1280 x 1024
/// screen with 10 px cells: 1080 x 864 at (100, 80)). The session stores
/// this rectangle with each trial, so the analysis maps gaze through it.
ScreenRect stimulus_rect(const PresenterConfig& config, int image_width, int image_height);

/// One flip.
struct FrameRecord {
  std::int64_t frame = 0;  ///< 0-based flip counter (the photodiode code)
  TimeUs deadline_us = 0;  ///< pacing deadline (0 with vsync)
  TimeUs before_swap_us = 0;
  TimeUs after_swap_us = 0;
  TimeUs flip_us = 0;      ///< after glFinish: the frame's timestamp
  TimeUs interval_us = 0;  ///< flip_us - previous flip_us (0 for the first)
  int dropped_before = 0;  ///< frames missed before this one
  Screen screen = Screen::blank;
  int trial = -1;
  std::int64_t photodiode_code = -1;  ///< read back (virtual photodiode), else -1
};

enum class PresenterEventKind {
  fixation_onset,   ///< first flip showing the fixation cross
  click,            ///< subject's click (mouse button or key)
  stimulus_onset,   ///< first flip showing the stimulus
  stimulus_offset,  ///< first flip after the stimulus (blank)
  target_onset,     ///< first flip showing a calibration target
  frames_dropped,   ///< a flip came late; detail = "dropped=N"
  aborted           ///< Escape pressed or window closed
};

struct PresenterEvent {
  PresenterEventKind kind = PresenterEventKind::click;
  TimeUs time_us = 0;  ///< flip time, or click processing time
  int trial = -1;
  double x_px = kNaN, y_px = kNaN;  ///< click / target position (top-left origin)
  std::string detail;               ///< "button=left", "key=32", "image=...", "dropped=3"
  /// "stimulus_onset trial=2 image=a.png" style text; host and device time both
  /// set to time_us (the presenter knows host time only).
  Message to_message() const;
};

/// Receives presenter events; implemented by the session runner (which
/// stores them as recording messages) or by tests.
class PresenterSink {
 public:
  virtual ~PresenterSink() = default;
  virtual void on_event(const PresenterEvent& event) = 0;
  /// Every flip (optional).
  virtual void on_frame(const FrameRecord& /*frame*/) {}
};

struct Trial {
  int index = 0;
  const Image* image = nullptr;  ///< RGB or gray; shown 1:1, centred
  std::string label;             ///< goes into the stimulus_onset detail
  double duration_s = 5.0;
  double blank_s = 1.0;
  /// Give up waiting for the click after this long (the trial then returns
  /// aborted, with an "aborted" event, detail "click timeout"); unset = wait.
  std::optional<double> click_timeout_s;
};

struct TrialResult {
  TimeUs fixation_onset_us = 0, click_us = 0, stimulus_onset_us = 0, stimulus_offset_us = 0;
  std::int64_t stimulus_frames = 0;
  int dropped_frames = 0;  ///< during this trial (fixation to end of blank)
  bool aborted = false;
};

struct Click {
  TimeUs time_us = 0;
  double x_px = kNaN, y_px = kNaN;  ///< cursor position (top-left origin)
  std::string source;               ///< "button=left" / "key=32"
};

struct PresenterTiming {
  bool vsync = false;
  double refresh_hz = 0;  ///< monitor report (0 unknown)
  double period_us = 0;   ///< frame period used for pacing and drop detection
  std::string reason;     ///< why vsync is or is not used
};

/// Where a presenter shows its frames.
enum class PresenterBackend { window, headless };
/// "window" or "headless". Throws InputError naming the value (with a
/// did-you-mean hint) for anything else.
PresenterBackend parse_presenter_backend(std::string_view name);
std::string_view to_string(PresenterBackend backend);

class Presenter {
 public:
  virtual ~Presenter() = default;

  /// Runs one trial (blocking): fixation until a click, stimulus for
  /// duration_s, blank for blank_s. Returns early with aborted = true on
  /// Escape or window close.
  virtual TrialResult run_trial(const Trial& trial) = 0;

  // Building blocks for the calibration state machine and custom sequences.
  virtual void show_blank() = 0;
  virtual void show_fixation() = 0;
  virtual void show_image(const Image& image) = 0;
  /// Calibration/validation target centred at (x, y) pixels, top-left origin.
  virtual void show_target(double x_px, double y_px) = 0;
  virtual void set_cursor_visible(bool visible) = 0;
  /// Flips one frame of the current screen; returns a click that arrived
  /// during it, if any. Non-blocking apart from the frame pacing.
  virtual std::optional<Click> step() = 0;
  /// Flips frames until a click (or the timeout elapses: nullopt).
  virtual std::optional<Click> wait_for_click(std::optional<double> timeout_s = std::nullopt) = 0;
  /// Queues a click as if the subject had made it at the cursor position it
  /// carries, stamped with the clock now (as a real click is when its event
  /// is processed): the headless backend's only input, and a test hook.
  virtual void post_click(Click click) = 0;
  /// True once Escape was pressed or the window was closed.
  virtual bool aborted() const = 0;

  /// Mirrors every following screen and image to `monitor` (null: none) and
  /// lets it draw after each flip, once the flip is swapped, finished and
  /// timestamped (see gaze_monitor.hpp for the timing rule). Attach before
  /// showing an image. The monitor must outlive the presenter or be detached.
  virtual void attach_monitor(GazeMonitor* monitor) = 0;

  /// Test and diagnostics hook: sleeps `stall_us` after drawing the next
  /// frame, before its pacing deadline (simulates a hiccup).
  virtual void inject_stall_us(TimeUs stall_us) = 0;

  virtual PresenterBackend backend() const = 0;
  virtual PresenterTiming timing() const = 0;
  virtual const std::vector<FrameRecord>& frames() const = 0;
  virtual int total_dropped_frames() const = 0;
  /// Writes the frames log (if configured) atomically. Called by the destructor
  /// too (errors there are swallowed); call it to see them.
  virtual void finish() = 0;
};

/// Opens a presenter. `sink` may be null; the clock and sink must outlive
/// the presenter. Throws RunError when the backend cannot start: the window
/// needs an X display ("glfw backend: no X display ..."), headless needs
/// Mesa's EGL ("egl backend: ...").
std::unique_ptr<Presenter> open_presenter(PresenterBackend backend, const PresenterConfig& config,
                                          Clock& clock, PresenterSink* sink);

/// Formats frame records as the --frames-log TSV (header + one line per flip).
std::string format_frames_log(const std::vector<FrameRecord>& frames);
/// round(interval / period) - 1 when interval > 1.5 period, else 0.
int dropped_frames_for_interval(double interval_us, double period_us);

}  // namespace persuade::stimulus
