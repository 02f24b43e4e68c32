#pragma once
// The simulated tracker: a virtual eye that looks at screen positions (from
// a gaze script, a steering handle or a random wander) and reports
// ISCAN-space coordinates through a non-linear eye-camera mapping.
//
// The mapping is screen -> camera (cubic + radial + cross terms, a small
// rotation and scale) followed by the tracker's own 5-point calibration,
// an affine camera -> screen fit. The cubic and radial terms lie outside the
// second-order polynomial that persuade's calibration fits, so calibration
// has something real to correct and can never be exact.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <vector>

#include "persuade/core/clock.hpp"
#include "persuade/tracker/calibration_points.hpp"
#include "persuade/tracker/iscan_protocol.hpp"
#include "persuade/tracker/tracker.hpp"

namespace persuade::tracker {

/// Where the eye looks (screen pixels) at a device time. NaN coordinates
/// mean the eye is closed (a blink): the sim: tracker reports track loss and
/// its 5-point calibration ignores an accept then.
/// Thread safety: gaze_at may be called from the tracker's thread while the
/// owner changes the source from another; implementations lock as needed.
class GazeSource {
 public:
  virtual ~GazeSource() = default;
  virtual ScreenPoint gaze_at(TimeUs device_time_us) = 0;
};

/// A gaze that a program steers: look_at(x, y, t) makes the eye land on
/// (x, y) at device time t + saccade_latency_us and stay there. Thread-safe.
class SteerableGaze final : public GazeSource {
 public:
  explicit SteerableGaze(ScreenPoint start, TimeUs saccade_latency_us = 150'000)
      : latency_us_(saccade_latency_us) {
    moves_.push_back({0, start});
  }
  void look_at(ScreenPoint target, TimeUs from_device_time_us);
  ScreenPoint gaze_at(TimeUs device_time_us) override;
  TimeUs saccade_latency_us() const { return latency_us_; }

 private:
  struct Move {
    TimeUs at_us;
    ScreenPoint to;
  };
  std::mutex mutex_;
  TimeUs latency_us_;
  std::vector<Move> moves_;  // sorted by time; pruned to the recent past
};

/// A gaze script: TSV with a header "time_ms<TAB>x_px<TAB>y_px" (more
/// columns ignored), times non-decreasing; linear interpolation between
/// rows, the last row held afterwards.
class ScriptedGaze final : public GazeSource {
 public:
  /// Throws InputError "<file>:<line>: ..." for malformed scripts.
  static std::shared_ptr<ScriptedGaze> load(const std::filesystem::path& file);
  ScreenPoint gaze_at(TimeUs device_time_us) override;
  TimeUs duration_us() const { return times_us_.empty() ? 0 : times_us_.back(); }

 private:
  std::vector<TimeUs> times_us_;
  std::vector<ScreenPoint> points_;
};

/// Seeded random fixations (250-600 ms) across the screen with instant
/// saccades; the default gaze of `sim:` without a script and of the emulator.
class WanderingGaze final : public GazeSource {
 public:
  WanderingGaze(int width_px, int height_px, std::uint64_t seed);
  ScreenPoint gaze_at(TimeUs device_time_us) override;

 private:
  std::mutex mutex_;
  int width_px_, height_px_;
  std::mt19937_64 rng_;
  TimeUs segment_end_us_ = 0;
  ScreenPoint current_{};
};

/// Coefficients of the eye-camera distortion, in normalised screen
/// coordinates u, v in [-1, 1]. `strength` scales the non-linear terms
/// (0 = purely affine, which the tracker's 5-point calibration inverts).
struct EyeDistortion {
  double strength = 1.0;
  double cubic = 0.025;  ///< u^3, v^3
  double radial = 0.02;  ///< u r^2, v r^2
  double cross = 0.04;   ///< u v (a camera tilt; inside the fit's class)
  double rotation_rad = 0.03;
  double camera_scale = 200;  ///< camera units per normalised unit
  double camera_offset = 256;
};

/// The virtual eye and the tracker electronics behind it.
/// Thread safety: not thread-safe; SimTracker serialises access.
class VirtualEye {
 public:
  VirtualEye(int width_px, int height_px, EyeDistortion distortion, double noise_px,
             double loss_probability, std::uint64_t seed,
             std::vector<ScreenPoint> five_points = {});

  /// Noise-free camera coordinates of the eye looking at `gaze`.
  TrackerPoint camera_of(ScreenPoint gaze) const;
  /// Noise-free tracker (ISCAN-space) output for `gaze`.
  TrackerPoint tracker_space_of(ScreenPoint gaze) const;
  /// One sample: tracker output with Gaussian eye noise (noise_px SD per
  /// axis, applied on the screen side), or nullopt for a lost track.
  std::optional<TrackerPoint> sample(ScreenPoint gaze);

  /// Command bytes of the tracker's 5-point calibration (IscanCommands):
  /// enter calibration, select point i, accept point (captures the camera
  /// position of `gaze` now). After the fifth point the tracker refits its
  /// affine camera -> screen mapping. Other bytes are ignored.
  void command(std::uint8_t byte, ScreenPoint gaze);
  /// How many 5-point calibrations have completed.
  int tracker_calibrations() const { return calibrations_; }
  const std::vector<ScreenPoint>& five_points() const { return five_points_; }

 private:
  TrackerPoint apply_affine(TrackerPoint camera) const;
  void fit_affine();

  int width_px_, height_px_;
  EyeDistortion distortion_;
  double noise_px_;
  double loss_probability_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::vector<ScreenPoint> five_points_;
  IscanCommands commands_;
  // camera -> tracker-space affine: out = a[0] + a[1] cx + a[2] cy (x), b likewise (y)
  double a_[3]{}, b_[3]{};
  bool calibrating_ = false;
  int selected_ = -1;
  std::vector<std::optional<TrackerPoint>> captured_;
  int calibrations_ = 0;
};

struct SimConfig {
  double rate_hz = 60;
  int width_px = 1280;
  int height_px = 1024;
  double noise_px = 0;
  double loss_probability = 0;
  std::uint64_t seed = 1;
  EyeDistortion distortion;
  IscanFormat format;  ///< words the sim reports (x, y, pupil by default)
  double pupil = 40;   ///< device units
};

/// The sim: backend. Samples are generated on demand in pull() for every
/// period elapsed on the clock since start() (sample i at device time
/// i x period; host time = start + the same offset), so a ManualClock gives
/// a deterministic fast simulation and a SteadyClock a real-time one.
/// Thread safety: as Tracker.
class SimTracker final : public Tracker {
 public:
  SimTracker(SimConfig config, Clock& clock, std::shared_ptr<GazeSource> gaze);
  void start() override;
  void stop() override;
  std::size_t pull(std::span<TrackerSample> out) override;
  std::vector<Message> pull_messages() override;
  void send_command(std::uint8_t byte) override;
  Capabilities capabilities() const override;
  TrackerStats stats() const override;

  /// Device time now (clock time since start()).
  TimeUs device_time_now_us() const;
  VirtualEye& eye() { return eye_; }
  const SimConfig& config() const { return config_; }

 private:
  SimConfig config_;
  Clock& clock_;
  std::shared_ptr<GazeSource> gaze_;
  VirtualEye eye_;
  TimeUs period_us_;
  TimeUs start_host_us_ = 0;
  std::int64_t next_index_ = 0;
  bool running_ = false;
  mutable std::mutex mutex_;
  TrackerStats stats_;
  std::vector<Message> messages_;
};

}  // namespace persuade::tracker
