#pragma once
// The session runner (`persuade run`): subject -> calibration -> validation
// -> trials in the subject's counterbalanced order -> recording store.
//
//  - The subject gets the first order slot no included subject holds, so an
//    excluded subject's order goes to the next subject recruited.
//  - Calibration and validation run through the presenter and the tracker's
//    calibration state machine; a subject who cannot pass is excluded with
//    the reason recorded.
//  - Every fixation cross is a drift check: the click counts only when the
//    gaze is within the protocol's tolerance of the cross; repeated failure
//    recalibrates (logged).
//  - Each trial attempt is a store record; it is complete once the blank
//    after the stimulus has been shown. Killed at any point, --resume starts
//    a new session at the first position without a complete attempt, with a
//    fresh calibration and drift check; the interrupted attempt stays,
//    flagged incomplete.
//  - Samples, clicks, onsets and offsets are recorded on the tracker's device
//    timeline (host times are mapped through the samples' two clocks).
//
// The presenter is a window (GLFW, X display) for real subjects, or headless
// (EGL surfaceless, no X server) for virtual subjects (SessionOptions::headless).
//
// Thread safety: run_session drives the presenter, so call it from the
// main thread (GLFW's rule).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "persuade/core/clock.hpp"
#include "persuade/core/screen.hpp"
#include "persuade/protocols/protocol.hpp"

namespace persuade::tracker {
class GazeSource;
class Tracker;
}

namespace persuade::protocols {

/// Where a session is.
enum class SessionPhase { starting, calibration, drift_check, trial, done, excluded };
/// "starting", "calibration", "drift check", "trial", "done", "excluded".
std::string_view to_string(SessionPhase phase);

/// What the experimenter sees while a subject runs.
struct SessionStatus {
  std::string subject;
  SessionPhase phase = SessionPhase::starting;
  int trial = 0;      ///< position being run
  int trials = 0;
  double tracker_rate_hz = 0;  ///< measured over the session
  std::int64_t dropped_records = 0;
  double track_loss_pct = 0;
  std::string last_validation;  ///< "passed: mean 11.2 px, max 24.0 px"
};

/// The one-line form: "S01 | trial 3/13 | 60.0 Hz | dropped 0 | lost 0.4 % |
/// validation passed: ..." (the terminal status line and the monitor title).
std::string format_status(const SessionStatus& status);

class SessionObserver {
 public:
  virtual ~SessionObserver() = default;
  virtual void on_status(const SessionStatus& status) = 0;
  virtual void on_note(const std::string& line) = 0;
};

/// A simulated subject for rehearsals, tests and the demo: told what the
/// screen shows (device time; screen pixels), it moves the sim: tracker's
/// eye and decides when to click. The runner never tells it which image is
/// which condition.
class VirtualSubject {
 public:
  virtual ~VirtualSubject() = default;
  /// The eye this subject moves (handed to the sim: tracker).
  virtual std::shared_ptr<tracker::GazeSource> gaze() = 0;
  virtual void on_target(ScreenPoint target, TimeUs device_time_us) = 0;
  virtual void on_fixation_cross(ScreenPoint centre, TimeUs device_time_us) = 0;
  /// `stimulus_png` is the image on screen, drawn into `drawn` (its own size
  /// centred, or scaled down: stimulus::stimulus_rect).
  virtual void on_stimulus(const std::filesystem::path& stimulus_png, const ScreenRect& drawn,
                           TimeUs device_time_us) = 0;
  virtual void on_blank(TimeUs device_time_us) = 0;
  /// True when the subject clicks on the current screen at `now_us`.
  virtual bool clicks_at(TimeUs device_time_us) = 0;
};

struct SessionOptions {
  std::string subject;            ///< pseudonymous code
  std::string tracker_uri;        ///< empty: the protocol's [study].tracker
  std::filesystem::path store;    ///< empty: the protocol's [study].store
  std::filesystem::path stimuli;  ///< empty: the protocol's stimulus folder
  bool resume = false;
  bool fullscreen = true;
  /// Present headless (stimulus::PresenterBackend::headless: offscreen, no X
  /// display) instead of in a window. It has no input device, so it needs a
  /// virtual subject (InputError otherwise).
  bool headless = false;
  std::filesystem::path frames_log;  ///< presenter --frames-log
  Clock* clock = nullptr;            ///< nullptr: a SteadyClock
  VirtualSubject* virtual_subject = nullptr;
  /// Use this tracker instead of opening tracker_uri (which then only labels
  /// the session in the store): not started; the runner starts and stops it.
  /// Must outlive run_session. The demo's emulated ISCAN chain comes in here.
  tracker::Tracker* tracker = nullptr;
  /// Presenter fast mode for virtual subjects: draw only frames whose screen
  /// content changed (PresenterConfig::redraw_only_on_change).
  bool redraw_only_on_change = false;
  SessionObserver* observer = nullptr;
  /// Open the experimenter's live-gaze monitor window (stimulus::GazeMonitor)
  /// next to the subject's: the subject's screen, the gaze trail, ROI
  /// outlines and the status line. Drawn after the subject's flips at 30 Hz.
  bool monitor = false;
  /// Test hook: stop (as if killed) right after this position's stimulus
  /// onset; 0 = never.
  int abort_after_onset_of = 0;
};

struct SessionOutcome {
  std::string subject;
  int order_slot = 0;  ///< 0-based
  std::int64_t session_id = 0;
  int first_position = 1;
  int trials_completed = 0;  ///< in this run
  bool excluded = false;
  std::string exclusion_reason;
  bool aborted = false;  ///< Escape / window closed / test hook
  int recalibrations = 0;
  int drift_failures = 0;
  std::int64_t samples = 0;
  std::int64_t monitor_frames = 0;  ///< frames the --monitor window drew
};

/// Runs one session. Throws InputError for a protocol/store/stimulus
/// mismatch (duplicate subject without --resume, nothing to resume,
/// stimuli built from another protocol version), RunError for device,
/// display or disk failures (after recording everything received).
SessionOutcome run_session(const Protocol& protocol, const SessionOptions& options);

}  // namespace persuade::protocols
