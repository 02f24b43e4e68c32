#pragma once
// Calibration and validation (Kim & Varshney 2008, section 6.2) as an
// explicit, non-blocking state machine that a presenter drives:
//
//   1. tracker_points: the tracker's own 5-point calibration (corners +
//      centre, in the tracker's order). With command bytes (IscanCommands)
//      the session sends "enter calibration" and "select point i" when a
//      point is shown and "accept point" on the click; otherwise the
//      operator accepts each point on the tracker side and the click only
//      advances.
//   2. dense_points: 13 points, each looked at and clicked. Per point the
//      session takes the samples in a window before the click, rejects
//      outliers (median/MAD), averages, and after the 13th fits a
//      second-order polynomial per axis from tracker space to screen pixels
//      (least squares, Eigen) and reports residuals.
//   3. validation: 16 seeded random points; accept when EVERY point's
//      accuracy is within accept_px (30 px ~ 0.75 deg on the paper's set-up).
//      Per point: accuracy (offset of the mean), precision (RMS
//      sample-to-sample and SD) in px and degrees, and data loss. Failing
//      points are redone singly (up to max_point_redos each); when a point
//      still fails, the attempt fails and calibration restarts from step 1;
//      after max_attempts the subject is marked excluded with the reason.
//
// Feed every pulled sample to add_samples() and report clicks with click();
// read status() each frame. Nothing blocks.
//
// Thread safety: not thread-safe; drive a session from one thread.
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "persuade/core/clock.hpp"
#include "persuade/core/display.hpp"
#include "persuade/core/error.hpp"
#include "persuade/tracker/calibration_points.hpp"
#include "persuade/tracker/iscan_protocol.hpp"
#include "persuade/tracker/tracker.hpp"

namespace persuade::tracker {

/// A second-order polynomial per axis from tracker space to screen pixels:
/// x_px = sum_k cx[k] t_k(u, v), y_px likewise, with terms
/// t = (1, u, v, u v, u^2, v^2) and u = (raw_x - centre_x) / scale,
/// v = (raw_y - centre_y) / scale (centring and scaling for conditioning).
struct QuadraticMap {
  double cx[6] = {0, 1, 0, 0, 0, 0};
  double cy[6] = {0, 0, 1, 0, 0, 0};
  double centre_x = 0, centre_y = 0, scale = 1;

  ScreenPoint apply(double raw_x, double raw_y) const;
  /// {"type":"quadratic","centre":[x,y],"scale":s,"cx":[6],"cy":[6]}
  std::string to_json() const;
  /// Accepts that object, or a calibration result that contains it under
  /// "fit". Throws InputError naming `where` and the bad field.
  static QuadraticMap from_json(std::string_view json, const SourceLocation& where);
};

/// Least-squares fit of screen = map(raw) over point pairs (at least 6 points
/// in general position). Throws RunError when the points are degenerate.
QuadraticMap fit_quadratic_map(std::span<const TrackerPoint> raw,
                               std::span<const ScreenPoint> screen);

/// Fills sample.gaze.x_px/y_px from raw coordinates (NaN for lost samples)
/// and sets kSampleValid when the sample is usable.
void apply_calibration(const QuadraticMap& map, TrackerSample& sample);

/// A sample the calibration can use: not a track loss, finite raw coordinates.
bool usable_for_calibration(const GazeSample& s);

struct CalibrationConfig {
  DisplayGeometry display;                  ///< pixels <-> degrees
  std::vector<ScreenPoint> tracker_points;  ///< empty: tracker_five_points(display)
  std::vector<ScreenPoint> dense_points;    ///< empty: dense_thirteen_points(display)
  int validation_count = 16;
  std::uint64_t validation_seed = 1;
  double accept_px = 30;              ///< every validation point within this
  double rate_hz = 60;                ///< for data loss (expected samples per window)
  TimeUs settle_us = 300'000;         ///< ignore samples this soon after a target appears
  TimeUs window_us = 500'000;         ///< use samples at most this long before the click
  double min_usable_fraction = 0.5;   ///< of the expected samples in the window
  double outlier_k = 3.0;             ///< dense points: reject beyond k x 1.4826 MAD
  double outlier_floor = 2.0;         ///< ...but never closer than this (tracker units)
  int max_point_redos = 2;            ///< automatic redos per failing validation point
  int max_point_retries = 5;          ///< clicks without usable data before an attempt fails
  int max_attempts = 3;               ///< calibrations before the subject is excluded
  bool send_tracker_commands = true;  ///< step 1 through command bytes
  IscanCommands commands;
  bool use_host_time = false;  ///< clicks and windows on host instead of device time
  /// Step 1 follows the tracker (Capabilities::calibration_paced_by_tracker,
  /// set from the tracker by the session): after enter_calibration the
  /// target is wherever the tracker's last TrackerCalibrationEvent put it,
  /// clicks do not advance, and the tracker's result ends the step.
  bool tracker_paced = false;
  TimeUs tracker_timeout_us = 60'000'000;  ///< step 1 fails after this long without an event
};

/// What a tracker that runs its own calibration reports, as message text:
///   "tracker_calibration_point index=I x_px=X y_px=Y"   (show point I)
///   "tracker_calibration_point_done index=I"
///   "tracker_calibration_result {JSON}"                  (per-point errors)
struct TrackerCalibrationEvent {
  enum class Kind { point, point_done, result };
  Kind kind = Kind::point;
  int index = -1;
  ScreenPoint target{kNaN, kNaN};
  std::string result_json;
};
/// nullopt for any other message (or a malformed one).
std::optional<TrackerCalibrationEvent> parse_tracker_calibration_message(std::string_view text);

enum class CalibrationPhase { tracker_points, dense_points, validation, accepted, excluded };
std::string_view phase_name(CalibrationPhase phase);

struct CalibrationStatus {
  CalibrationPhase phase = CalibrationPhase::tracker_points;
  int attempt = 1;      ///< 1-based
  int point_index = 0;  ///< index into the phase's point list
  int points_done = 0;  ///< of the phase
  int points_total = 0;
  ScreenPoint target;                ///< where to show the target now
  std::uint64_t target_serial = 0;   ///< changes whenever a (new or repeated) target is shown
  bool waiting_for_samples = false;  ///< clicked; samples up to the click have not arrived yet
  std::string message;               ///< last notice for the operator, e.g. a point to click again
  bool finished() const {
    return phase == CalibrationPhase::accepted || phase == CalibrationPhase::excluded;
  }
};

struct DensePointResult {
  int index = 0;
  ScreenPoint target;
  TrackerPoint raw_mean;  ///< after outlier rejection
  int samples_used = 0;
  int samples_rejected = 0;  ///< outliers
  int samples_unusable = 0;  ///< track loss
  ScreenPoint fitted;        ///< map(raw_mean)
  double residual_px = 0;
  double residual_deg = 0;
};

struct ValidationPointResult {
  int index = 0;
  ScreenPoint target;
  ScreenPoint mean;  ///< mean calibrated gaze
  double accuracy_px = 0, accuracy_deg = 0;
  double rms_s2s_px = 0, rms_s2s_deg = 0;  ///< precision: RMS of sample-to-sample distances
  double sd_px = 0, sd_deg = 0;            ///< precision: sqrt(var x + var y)
  double bcea_px2 = 0, bcea_deg2 = 0;      ///< precision: 68 % BCEA (core/precision.hpp)
  double data_loss = 0;                    ///< 1 - usable / expected samples in the window (0..1)
  int samples = 0;                         ///< usable samples
  int redos = 0;
  bool passed = false;
};

struct CalibrationResult {
  bool accepted = false;
  bool excluded = false;
  std::string exclusion_reason;
  int attempts = 0;
  std::optional<QuadraticMap> fit;
  std::vector<DensePointResult> dense;
  double mean_residual_px = 0, max_residual_px = 0, max_residual_deg = 0;
  std::vector<ValidationPointResult> validation;
  /// The tracker's own calibration result (a tracker-paced step 1), as the
  /// tracker reported it; empty when there is none.
  std::string tracker_result_json;
  double mean_accuracy_px = 0, max_accuracy_px = 0;
  double mean_accuracy_deg = 0, max_accuracy_deg = 0;
  /// One JSON object (fit, per-point dense and validation results, verdict).
  std::string to_json(const DisplayGeometry& display) const;
};

class CalibrationSession {
 public:
  /// `tracker` receives the command bytes of step 1 (may be nullptr, or a
  /// tracker without accepts_calibration_commands: the operator then accepts
  /// points on the tracker side).
  CalibrationSession(CalibrationConfig config, Tracker* tracker);

  /// Shows the first target. `now_us` is on the samples' timeline.
  void begin(TimeUs now_us);
  /// Every sample pulled from the tracker, in order.
  void add_samples(std::span<const TrackerSample> samples);
  /// Every message pulled from the tracker (a tracker-paced step 1 follows
  /// its TrackerCalibrationEvents; others are ignored).
  void add_message(const Message& message);
  /// The subject clicked (or the operator accepted) the current target at
  /// `time_us` on the samples' timeline. Ignored while waiting for samples
  /// or when finished.
  void click(TimeUs time_us);
  /// Measure validation point `index` again (operator's choice); allowed in
  /// validation and after acceptance. Throws InputError for a bad index.
  void redo_point(int index);
  /// Discards this attempt and starts again at step 1 (counts as an attempt).
  void restart(TimeUs now_us);

  CalibrationStatus status() const { return status_; }
  const CalibrationResult& result() const { return result_; }
  const CalibrationConfig& config() const { return config_; }
  const std::vector<ScreenPoint>& validation_points() const { return validation_points_; }

 private:
  struct Window {
    std::vector<const TrackerSample*> usable;
    int unusable = 0;
    double expected = 0;
  };
  TimeUs time_of(const TrackerSample& s) const;
  void show(CalibrationPhase phase, int index, TimeUs now_us);
  void finish_point();
  Window window_for_click() const;
  void finish_dense_point(const Window& w);
  void finish_validation_point(const Window& w);
  void fit_and_start_validation();
  void next_validation_target();
  void fail_attempt(const std::string& reason);
  void send(std::uint8_t byte);
  void wait_for_tracker(TimeUs now_us);
  void point_unusable(int usable, int needed);

  CalibrationConfig config_;
  Tracker* tracker_;
  std::vector<ScreenPoint> validation_points_;
  CalibrationStatus status_;
  CalibrationResult result_;
  std::deque<TrackerSample> recent_;
  TimeUs latest_time_us_ = 0;
  TimeUs onset_us_ = 0;
  TimeUs click_us_ = 0;
  int retries_ = 0;
  std::vector<TrackerPoint> dense_raw_;
  std::vector<int> validation_queue_;
  bool first_validation_pass_ = true;
};

/// Options for driving a session headless against a simulated eye.
struct HeadlessRunOptions {
  TimeUs dwell_us = 1'000'000;  ///< from a target appearing to the click
  TimeUs step_us = 10'000;      ///< how far the clock moves between pulls
  /// Where the virtual subject actually looks for a target (default: at it).
  std::function<ScreenPoint(const CalibrationStatus&)> aim;
  TimeUs time_limit_us = 600'000'000;  ///< give up (RunError) after this much device time
};

class SteerableGaze;
/// Runs `session` to its end: the virtual eye looks at each target, the
/// clock advances (a ManualClock makes this instant), samples are pulled
/// and fed, and the target is clicked after the dwell. The tracker must be
/// started; its samples' timeline must be the session's.
void run_headless_calibration(CalibrationSession& session, Tracker& tracker, SteerableGaze& eye,
                              Clock& clock, const HeadlessRunOptions& options = {});

}  // namespace persuade::tracker
