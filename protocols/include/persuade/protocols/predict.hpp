#pragma once
// `persuade predict`: virtual observers (observer.hpp) on a protocol's
// stimuli, analysed the way the study is (docs/observers.md).
//
// Per observer and study image: the fixation cross, then the image for the
// protocol's stimulus_ms; gaze sampled at the protocol tracker's rate (no
// tracker, no presenter, a perfect calibration: the observers' slow
// calibration drift is switched off); the paper's fixation detector; the
// duration-weighted ROI fixation share against each region's mask
// (analysis/trial_metrics.hpp). Per image set x method x region: the mean
// share over observers with a 95 % t interval; per image set (and region)
// the paired differences persuasion - original, persuasion - Gaussian and
// Gaussian - original with the paired t-test and the number of subjects a
// paired two-sided t-test at alpha = 0.05 needs for 80 % power
// (analysis/power.hpp, effect d_z of the predicted differences).
//
// Per image set (region ""), each observer's share is the mean over the
// set's regions: the paper's subjects saw each method once per set, on one
// region or the other.
//
// Thread safety: the functions share no state.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "persuade/core/method.hpp"
#include "persuade/core/progress.hpp"
#include "persuade/protocols/observer.hpp"
#include "persuade/protocols/protocol.hpp"
#include "persuade/protocols/stimuli.hpp"

namespace persuade::protocols {

struct PredictOptions {
  int observers = 18;
  std::uint64_t seed = 1;  ///< of the observer population
  double rate_hz = 0;      ///< 0: the rate of the protocol's tracker URI (default 60)
  double power = 0.8;
  double alpha = 0.05;
  /// Test hook: a planted attention bias per image (observers never see
  /// masks or labels; a test may, to plant an effect). Empty: none.
  std::function<AttentionBias(const StimulusImage&)> planted_bias;
  Progress* progress = nullptr;
};

/// The predicted ROI fixation share of one (image set, method, region).
struct CellPrediction {
  std::string image_set;
  Method method = Method::original;
  std::string region;               ///< "" = mean over the set's regions
  std::vector<double> roi_percent;  ///< per observer (0-100)
  double mean_percent = 0;
  double ci_low = 0, ci_high = 0;  ///< 95 % t interval of the mean
};

/// A predicted paired difference a - b and the study it needs.
struct ContrastPrediction {
  std::string image_set;
  std::string region;  ///< "" = per image set
  Method a = Method::persuasion, b = Method::original;
  double mean_diff = 0;  ///< percentage points
  double ci_low = 0, ci_high = 0;
  double t = 0, p = 1;
  double d_z = 0;  ///< mean / SD of the differences
  /// Real-valued subjects for `power` (round up); +inf when the predicted
  /// difference is 0 or the power cannot be reached.
  double n_required = 0;
};

struct PredictResult {
  int observers = 0;
  double rate_hz = 0;
  double stimulus_ms = 0;
  double seconds = 0;  ///< wall time of the observation
  std::vector<CellPrediction> cells;
  std::vector<ContrastPrediction> contrasts;

  const CellPrediction* cell(std::string_view set, Method method, std::string_view region) const;
  const ContrastPrediction* contrast(std::string_view set, std::string_view region, Method a,
                                     Method b) const;
};

/// Runs the observers on the study images of `manifest` (built from
/// `protocol`). Throws InputError when an image or mask of the protocol is
/// missing from the manifest, or observers < 2.
PredictResult predict_attention(const Protocol& protocol, const StimulusManifest& manifest,
                                const PredictOptions& options);

/// The sample rate of a tracker URI's "rate=" query (60 without one).
double tracker_rate_hz(std::string_view tracker_uri);

/// `--sweep lambda-plus=FROM:TO:STEP`.
struct SweepSpec {
  std::string parameter;  ///< "lambda-plus"
  double from = 0, to = 0, step = 0;
  std::vector<double> values() const;  ///< from, from + step, ... <= to (+1e-9)
};
/// Throws InputError with a one-line message naming what is wrong, e.g.
/// "--sweep: expected PARAMETER=FROM:TO:STEP (e.g. lambda-plus=0.1:0.3:0.05), got 'x'".
SweepSpec parse_sweep(std::string_view text);

struct SweepPoint {
  double lambda_plus = 0;
  std::filesystem::path stimuli;  ///< the per-value stimulus folder
  PredictResult prediction;
};

/// Per value: every image set's lambda_plus set to it and lambda_minus to
/// min(lambda_minus, lambda_plus), stimuli built (cached) into
/// `base_dir`/lambda-plus-<value>/ without the fillers, observers run.
std::vector<SweepPoint> sweep_lambda_plus(const Protocol& protocol, const SweepSpec& spec,
                                          const std::filesystem::path& base_dir,
                                          const BuildOptions& build, const PredictOptions& options);

}  // namespace persuade::protocols
