#pragma once
// Virtual observers: simulated people who look at a stimulus the way people
// look at pictures (docs/observers.md).
//
// What an observer sees of a stimulus is only what a person would: the
// rendered pixels (STEM.png) and, when present, the rendered mesh saliency of
// the visible surface (STEM.saliency.png beside it, written by `persuade
// protocol build`). Never the ROI mask, the method or the file name's meaning.
//
// Model, per stimulus:
//   priority = centre_bias(image_weight * image_saliency + mesh_weight *
//              mesh_saliency + bias_weight * attention_bias)
//   image saliency: spectral residual (Hou & Zhang 2007) + fine-grained
//   static saliency (Montabone & Soto 2010), OpenCV contrib, each normalised
//   to a maximum of 1; both maps blurred by a Gaussian (blur_sd_px, about 1
//   degree on the paper's display).
//   The next fixation is drawn with probability proportional to
//   priority^selection_exponent x exp(-ior_strength x inhibition) x
//   exp(-amplitude / amplitude_scale_deg), where inhibition is the sum over
//   past fixations of Gaussians of ior_radius_deg decaying with ior_decay_ms
//   (inhibition of return).
// Fixation durations: gamma (fixation_mean_ms, fixation_sd_ms). Saccades:
// straight, minimum-jerk position profile, duration 2.2 ms/deg x amplitude +
// 21 ms, so peak velocity 1.875 A / D saturates with amplitude. Within a
// fixation: a linear drift (drift_deg_s, random direction) plus white
// fixational noise (noise_sd_deg per axis). Blinks: a Poisson process
// (blink_rate_per_min) placed at fixation starts, lasting gamma
// (blink_mean_ms, 25 ms SD) clamped to [80, 300] ms; the gaze is NaN then
// (the sim: tracker reports track loss).
// Calibration targets and fixation crosses: the observer looks at them after
// a saccade latency (gamma, latency_mean_ms) and stays, landing with a
// per-target error (target_error_deg SD per axis), in sub-fixations with the
// same noise and drift. A slow systematic drift of the whole gaze
// (calibration_drift_deg_per_min, one direction per subject, from the first
// event) makes a calibration go stale, so validation quality depends on the
// subject's parameters.
//
// Determinism: every plan is a function of the seed, the sequence of on_*
// calls and the screen contents; gaze_at is then a pure function of device
// time (noise is a hash of the seed and the time), so two calls with the
// same time return the same point.
//
// Thread safety: gaze_at (through gaze()) may be called from the tracker's
// thread while the on_* methods run on another; the plan is swapped under a
// mutex. AttentionMapCache is thread-safe.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "persuade/core/display.hpp"
#include "persuade/protocols/session.hpp"

namespace persuade::protocols {

/// A planted extra priority: a float grid (row-major, width x height,
/// non-negative) stretched over the stimulus image, normalised to a maximum
/// of 1 and added with `weight` to the normalised content saliency. For tests
/// and calibration studies only: a real observer has no such term.
struct AttentionBias {
  int width = 0;
  int height = 0;
  std::vector<float> values;
  double weight = 0;  ///< 0 disables it
  bool empty() const { return weight == 0 || values.empty(); }
};

/// Per-subject parameters. Units in the names; defaults are a typical adult
/// in free viewing (docs/observers.md lists the sources).
struct ObserverParams {
  std::uint64_t seed = 1;
  // Fixations and saccades.
  double fixation_mean_ms = 280;     ///< gamma mean of fixation durations
  double fixation_sd_ms = 110;       ///< gamma SD
  double latency_mean_ms = 200;      ///< saccade latency to a new target/cross (gamma, SD 40 ms)
  double saccade_ms_per_deg = 2.2;   ///< main sequence: duration = slope x amplitude + intercept
  double saccade_intercept_ms = 21;  ///<
  // Fixational eye movements.
  double noise_sd_deg = 0.03;  ///< white noise per axis per sample (tremor + measurement)
  double drift_deg_s = 0.2;    ///< drift speed within a fixation
  // Blinks.
  double blink_rate_per_min = 12;
  double blink_mean_ms = 150;
  // Targets (calibration, validation, fixation crosses).
  double target_error_deg = 0.2;               ///< landing error SD per axis, per target
  double calibration_drift_deg_per_min = 0.3;  ///< slow systematic drift of all gaze
  double click_after_ms = 900;                 ///< click this long after a target/cross appears
  // Where to look on a stimulus.
  double image_saliency_weight = 0.5;
  double mesh_saliency_weight = 0.5;
  // Image saliency = the weighted mean of its channels (AttentionMaps).
  double spectral_weight = 0.5;
  double spectral_fine_weight = 0;
  double fine_grained_weight = 0.5;
  double colour_weight = 0;
  double content_floor = 1e-3;         ///< added to the content: blank areas stay reachable
  double centre_bias = 0.5;         ///< 0 = none, 1 = priority x centre Gaussian
  double centre_bias_sd_deg = 8;    ///< SD of the centre Gaussian, horizontal
  double centre_bias_sd_y_deg = 8;  ///< and vertical
  double selection_exponent = 2.0;  ///< sharpness of target choice
  double ior_radius_deg = 1.5;      ///< inhibition of return: Gaussian SD
  double ior_strength = 3.0;        ///< exp(-strength) at a just-fixated spot
  double ior_decay_ms = 2500;       ///< time constant of its recovery
  double amplitude_scale_deg = 8;   ///< preference for short saccades
  double plan_horizon_ms = 30000;   ///< scanpath planned this far ahead per screen
  AttentionBias attention_bias;     ///< planted, tests only

  /// Throws InputError naming the parameter when one is out of range.
  void validate() const;
};

/// Per-subject parameters drawn from `seed` (subject i gets seed-derived
/// noise, drift, fixation mean and centre bias). Calibrated so that about
/// 10-20 % of subjects fail the paper's validation rule (every one of 16
/// points within 30 px, 2 redos, 3 attempts); see docs/observers.md.
std::vector<ObserverParams> observer_population(int count, std::uint64_t seed);

/// What an observer sees of one stimulus, on a coarse grid over the image.
struct AttentionMaps {
  int image_width = 0, image_height = 0;  ///< stimulus pixels
  int grid_width = 0, grid_height = 0;    ///< cells
  double cell_px = 16;                    ///< cell size in stimulus pixels
  // Image-saliency channels (grid, each max 1; docs/observers.md):
  std::vector<float> spectral;       ///< spectral residual of the grey image, 64 x 64
  std::vector<float> spectral_fine;  ///< the same at 128 x 128
  std::vector<float> fine_grained;   ///< Montabone & Soto, 320 px wide
  std::vector<float> colour;         ///< spectral residual of Lab a and b (0 for grey images)
  std::vector<float> mesh_saliency;       ///< grid, max 1; empty without STEM.saliency.png
};

/// Computes the maps of `stimulus_png` (and STEM.saliency.png when it
/// exists) as drawn at drawn_width_px x drawn_height_px (0: the file's own
/// size). Throws InputError "<file>: cannot read image".
AttentionMaps compute_attention_maps(const std::filesystem::path& stimulus_png, double cell_px = 16,
                                     double blur_sd_px = 40, int drawn_width_px = 0,
                                     int drawn_height_px = 0);

/// The chance of each grid cell to be chosen as the next target before
/// inhibition of return and the saccade-length preference:
/// priority^selection_exponent, scaled to a maximum of 1 (grid, row-major).
/// The observer's priority map as `persuade observe` writes it.
std::vector<double> selection_map(const AttentionMaps& maps, const ObserverParams& params,
                                  const DisplayGeometry& display, ScreenPoint top_left);

/// Path of the mesh-saliency image of a stimulus: STEM.saliency.png.
std::filesystem::path mesh_saliency_path(const std::filesystem::path& stimulus_png);

/// Maps computed once per file and drawn size (keyed by path, file size,
/// modification time and drawn size; 0 x 0: the file's own size).
class AttentionMapCache {
 public:
  std::shared_ptr<const AttentionMaps> get(const std::filesystem::path& stimulus_png,
                                           int drawn_width_px = 0, int drawn_height_px = 0);

 private:
  std::mutex mutex_;
  std::vector<std::pair<std::string, std::shared_ptr<const AttentionMaps>>> entries_;
};

/// One piece of a planned gaze timeline (screen px, device time).
struct GazeSegment {
  enum class Kind { fixation, saccade, blink };
  Kind kind = Kind::fixation;
  TimeUs start_us = 0;
  TimeUs end_us = 0;            ///< exclusive
  double x0_px = 0, y0_px = 0;  ///< fixation: centre at start; saccade: from
  double x1_px = 0, y1_px = 0;  ///< fixation: centre at end (drift); saccade: to
  double amplitude_deg = 0;     ///< saccades
};

/// A virtual observer for one subject. Use gaze() as the sim: tracker's eye.
class VirtualObserver final : public VirtualSubject {
 public:
  /// `cache` may be shared between observers (nullptr: a private one).
  VirtualObserver(ObserverParams params, DisplayGeometry display,
                  std::shared_ptr<AttentionMapCache> cache = nullptr);
  ~VirtualObserver() override;

  std::shared_ptr<tracker::GazeSource> gaze() override;
  void on_target(ScreenPoint target, TimeUs device_time_us) override;
  void on_fixation_cross(ScreenPoint centre, TimeUs device_time_us) override;
  void on_stimulus(const std::filesystem::path& stimulus_png, const ScreenRect& drawn,
                   TimeUs device_time_us) override;
  void on_blank(TimeUs device_time_us) override;
  bool clicks_at(TimeUs device_time_us) override;

  /// Looks at a stimulus whose maps are already computed (predict's path).
  void view(const AttentionMaps& maps, ScreenPoint top_left, TimeUs device_time_us);

  /// Screen gaze at a device time (NaN, NaN during a blink). Pure once the
  /// screen is known; thread-safe.
  struct Point {
    double x_px, y_px;
  };
  Point gaze_at(TimeUs device_time_us) const;
  /// The plan from `from_us` on (copies; for tests and reports).
  std::vector<GazeSegment> plan(TimeUs from_us = 0) const;
  const ObserverParams& params() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

/// The virtual subject of a rehearsal (`persuade run --virtual-subject`) and
/// of the session tests: a VirtualObserver with the default (typical adult)
/// parameters and `seed`, but no blinks, no drift and 0.1° target landing
/// error, so it passes the paper's validation every time. The demo's
/// subjects are drawn from observer_population() instead.
std::unique_ptr<VirtualObserver> make_rehearsal_observer(const DisplayGeometry& display,
                                                         std::uint64_t seed);

}  // namespace persuade::protocols
