#pragma once
// Value types stored in and read back from a recording store (one SQLite
// file per study; see docs/store.md for the schema and the guarantees).
//
// Conventions: times are microseconds (TimeUs) on the tracker's device
// timeline unless the name says host_ or _unix_; screen positions are pixels
// with the origin at the top-left, x right, y down; NaN means "unknown" and is
// stored as SQL NULL. Ids are assigned by the store (SQLite rowids, >= 1).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "persuade/core/clock.hpp"
#include "persuade/core/display.hpp"
#include "persuade/core/gaze.hpp"
#include "persuade/core/method.hpp"
#include "persuade/core/screen.hpp"

namespace persuade::store {

/// Version of the table layout, kept in `PRAGMA user_version`. A store with
/// another value is refused with an InputError.
inline constexpr int kSchemaVersion = 3;

/// The study a store belongs to: written once when the store is created.
struct StudyInfo {
  std::string name;                            ///< e.g. "kim-varshney-2008"
  std::string protocol_hash;                   ///< hex SHA-256 of the protocol file
  std::string protocol_version;                ///< the protocol's own version string
  std::string program_version;                 ///< persuade version that created the store
  std::map<std::string, std::uint64_t> seeds;  ///< named seeds ("order", "validation")
  std::int64_t created_unix_s = 0;  ///< wall clock at creation (0: filled in by create())
  DisplayGeometry display;          ///< the screen the stimuli are shown on
  std::string protocol_text;        ///< the protocol file itself (may be empty)
};

enum class SubjectStatus { included, excluded };
std::string_view to_string(SubjectStatus s);
/// "included" / "excluded"; throws InputError otherwise.
SubjectStatus parse_subject_status(std::string_view text);

/// A subject, identified only by a pseudonymous code.
struct SubjectRecord {
  std::string code;  ///< pseudonymous id, unique within the study
  SubjectStatus status = SubjectStatus::included;
  std::string exclusion_reason;  ///< empty unless excluded
  std::int64_t order_index = 0;  ///< index of the counterbalanced order assigned
  /// Only fields the protocol declares; usually empty.
  std::map<std::string, std::string> fields;
  std::int64_t created_unix_s = 0;  ///< 0: filled in by add_subject()
};

/// One continuous recording of a subject: one tracker timeline. A resumed
/// run starts a new session (its device time restarts).
struct SessionRecord {
  std::int64_t id = 0;  ///< assigned by begin_session()
  std::string subject_code;
  std::int64_t number = 0;             ///< 1, 2, ... per subject (0: next free number)
  std::string tracker_uri;             ///< e.g. "sim:", "iscan:/dev/ttyUSB0?rate=60"
  double sampling_rate_hz = 60;        ///< nominal tracker rate
  std::string recorded_eye = "right";  ///< "left", "right" or "cyclopean" (BIDS RecordedEye)
  std::int64_t started_unix_ms = 0;    ///< 0: filled in by begin_session()
  std::int64_t ended_unix_ms = 0;      ///< 0 while open / when the run was killed
};

/// One calibration target and what the fit made of it.
struct CalibrationPoint {
  double target_x_px = kNaN;
  double target_y_px = kNaN;
  double raw_x = kNaN;  ///< mean tracker-space position used for the fit
  double raw_y = kNaN;
  double fitted_x_px = kNaN;  ///< the fitted mapping applied to raw_x/raw_y
  double fitted_y_px = kNaN;
  double residual_px = kNaN;  ///< distance fitted - target
  std::int64_t samples_used = 0;
};

/// A fitted tracker-space -> screen mapping (paper section 6.2, step 2).
struct CalibrationRecord {
  std::int64_t id = 0;  ///< assigned by add_calibration()
  std::int64_t session_id = 0;
  TimeUs device_time_us = 0;  ///< when the fit was accepted
  /// The fitted map as its own JSON (tracker::QuadraticMap::to_json:
  /// {"type":"quadratic",...}, what `tracker record --calibration` reads);
  /// empty when no map was fitted and in rows written before version 3.
  std::string map_json;
  /// The map's kind ("quadratic"). Rows written before version 3 name a
  /// coefficient layout here and carry the coefficients below instead of
  /// map_json; newer rows leave the coefficients empty.
  std::string model;
  std::vector<double> coefficients_x;
  std::vector<double> coefficients_y;
  std::vector<CalibrationPoint> points;
  double mean_residual_px = kNaN;
  double max_residual_px = kNaN;
};

/// One validation target (BIDS-style accuracy / precision per point).
struct ValidationPoint {
  int point_index = 0;  ///< 0-based index in the validation set
  int attempt = 1;      ///< 1, 2, ... when a single point is redone
  double target_x_px = kNaN;
  double target_y_px = kNaN;
  double accuracy_px = kNaN;  ///< distance of the mean gaze from the target
  double accuracy_deg = kNaN;
  double precision_rms_s2s_px = kNaN;  ///< RMS of sample-to-sample distances
  double precision_rms_s2s_deg = kNaN;
  double precision_sd_px = kNaN;  ///< SD of positions about their mean
  double precision_sd_deg = kNaN;
  double precision_bcea_px2 = kNaN;  ///< 68 % bivariate contour ellipse area
  double precision_bcea_deg2 = kNaN;
  double data_loss = kNaN;  ///< fraction 0..1 of samples without valid gaze
  bool passed = false;
};

struct ValidationRecord {
  std::int64_t id = 0;  ///< assigned by add_validation()
  std::int64_t session_id = 0;
  std::optional<std::int64_t> calibration_id;  ///< the calibration validated
  TimeUs device_time_us = 0;
  double threshold_px = 30;  ///< acceptance: every point within this
  bool passed = false;
  std::vector<ValidationPoint> points;
};

enum class TrialStatus { incomplete, complete, excluded };
std::string_view to_string(TrialStatus s);
/// "incomplete" / "complete" / "excluded"; throws InputError otherwise.
TrialStatus parse_trial_status(std::string_view text);

/// One attempt at one trial of a subject's order. A trial re-run after a
/// crash is a new record with attempt + 1; readers pick exactly one complete
/// attempt per (subject, position) and never mix attempts.
struct TrialRecord {
  std::int64_t id = 0;  ///< assigned by begin_trial()
  std::string subject_code;
  std::int64_t session_id = 0;
  int position = 0;       ///< 1-based position in the subject's order
  std::string image_set;  ///< e.g. "golfball"; the filler set's name for fillers
  Method method = Method::original;
  std::string region;  ///< region analysed against; empty for fillers
  bool filler = false;
  std::string image;          ///< stimulus id within the protocol
  std::string stimulus_path;  ///< as recorded (relative to the protocol's stimulus folder)
  std::string stimulus_sha256;
  std::string roi_mask_path;  ///< empty for fillers
  std::string roi_mask_sha256;
  ScreenRect placement;  ///< where the stimulus image was drawn
  TimeUs onset_device_us = 0;              ///< stimulus onset (first frame shown)
  std::optional<TimeUs> offset_device_us;  ///< stimulus offset; empty while running
  int attempt = 1;                         ///< 1, 2, ... (0 in begin_trial: next free attempt)
  TrialStatus status = TrialStatus::incomplete;
  std::int64_t dropped_frames = 0;
};

/// A message as stored: the core Message plus where it belongs.
struct MessageRecord {
  std::int64_t id = 0;
  std::int64_t session_id = 0;
  std::optional<std::int64_t> trial_id;
  Message message;
};

}  // namespace persuade::store
