#pragma once
// Gaze value types shared by tracker, store, protocols and analysis.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "persuade/core/clock.hpp"

namespace persuade {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Validity and provenance bits of one sample.
enum SampleFlags : std::uint32_t {
  kSampleValid = 1u << 0,          ///< screen coordinates usable
  kSampleTrackLost = 1u << 1,      ///< tracker reported (0,0) / no pupil
  kSampleSuspectedDrop = 1u << 2,  ///< host-time gap > 1.5 periods before it
  kSampleAfterReconnect = 1u << 3, ///< first sample after a reconnect gap
};

/// One tracker sample with both clocks. Coordinates are NaN when unknown.
struct GazeSample {
  std::int64_t index = 0;    ///< record counter since start of acquisition
  TimeUs device_time_us = 0; ///< tracker timeline
  TimeUs host_time_us = 0;   ///< steady clock when the record's last byte arrived
  double raw_x = kNaN;       ///< tracker-space coordinates (device units)
  double raw_y = kNaN;
  double x_px = kNaN;        ///< screen pixels after calibration (origin top-left)
  double y_px = kNaN;
  double pupil = kNaN;       ///< device units
  /// The tracker's own confidence in the sample, 0..1 (Pupil Core's gaze
  /// confidence); NaN for trackers that report none (ISCAN, Gazepoint).
  double confidence = kNaN;
  std::uint32_t flags = 0;   ///< SampleFlags

  bool valid() const { return (flags & kSampleValid) != 0; }
};

/// A gaze recording as structure-of-arrays, the form the analysis works on.
/// All vectors have the same length. time_us is non-decreasing.
struct GazeTrace {
  std::vector<TimeUs> time_us;
  std::vector<double> x_px;   ///< NaN where not valid
  std::vector<double> y_px;
  std::vector<double> pupil;  ///< NaN where absent
  std::vector<std::uint8_t> valid;  ///< 1 usable, 0 track loss / missing
  /// The sampling interval the recording declares (an EyeLink file's
  /// `SAMPLES ... RATE r`: 1e6 / r), 0 when it declares none; fixation
  /// detection uses it instead of estimating one from the timestamps.
  double declared_interval_us = 0;

  std::size_t size() const { return time_us.size(); }
  void reserve(std::size_t n);
  void push_back(TimeUs t, double x, double y, double pupil_value, bool is_valid);
};

/// A detected fixation. Times on the trace's timeline.
struct Fixation {
  TimeUs onset_us = 0;    ///< time of the first sample
  TimeUs offset_us = 0;   ///< onset + duration (end of the last sample period)
  double duration_ms = 0; ///< n * sampling interval (paper convention)
  double x_px = kNaN;     ///< centroid
  double y_px = kNaN;
  std::int64_t first_sample = 0;  ///< index into the trace
  std::int64_t sample_count = 0;
};

/// A timestamped event in a recording ("stimulus_onset", "click", ...).
struct Message {
  TimeUs device_time_us = 0;
  TimeUs host_time_us = 0;
  std::string text;
};

}  // namespace persuade
