// The virtual observer: scanpath planning and the gaze timeline.
#include "persuade/protocols/observer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "persuade/core/error.hpp"
#include "persuade/tracker/sim.hpp"

namespace persuade::protocols {
namespace fs = std::filesystem;

namespace {

constexpr double kNaNValue = std::numeric_limits<double>::quiet_NaN();

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

double unit_from_bits(std::uint64_t bits) {
  return (static_cast<double>(bits >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

// Two independent standard normals that depend only on (seed, t): the
// fixational noise is a pure function of device time.
void hashed_normals(std::uint64_t seed, TimeUs t, double& n1, double& n2) {
  const std::uint64_t h = splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(t)));
  const double u1 = unit_from_bits(h);
  const double u2 = unit_from_bits(splitmix64(h));
  const double r = std::sqrt(-2.0 * std::log(u1));
  n1 = r * std::cos(2 * M_PI * u2);
  n2 = r * std::sin(2 * M_PI * u2);
}

double gamma_draw(std::mt19937_64& rng, double mean, double sd) {
  const double shape = (mean / sd) * (mean / sd);
  std::gamma_distribution<double> g(shape, mean / shape);
  return g(rng);
}

TimeUs ms_to_us(double ms) {
  return static_cast<TimeUs>(std::llround(ms * 1000.0));
}

// Minimum-jerk position profile s(tau), tau in [0, 1].
double minimum_jerk(double tau) {
  const double t3 = tau * tau * tau;
  return t3 * (10 - 15 * tau + 6 * tau * tau);
}

void require(bool ok, const char* what) {
  if (!ok) throw InputError(std::string("observer parameter ") + what);
}

}  // namespace

void ObserverParams::validate() const {
  require(fixation_mean_ms > 0 && std::isfinite(fixation_mean_ms), "fixation_mean_ms must be > 0");
  require(fixation_sd_ms > 0 && std::isfinite(fixation_sd_ms), "fixation_sd_ms must be > 0");
  require(latency_mean_ms > 0, "latency_mean_ms must be > 0");
  require(saccade_ms_per_deg >= 0 && saccade_intercept_ms > 0,
          "saccade_intercept_ms must be > 0 and saccade_ms_per_deg >= 0");
  require(noise_sd_deg >= 0, "noise_sd_deg must be >= 0");
  require(drift_deg_s >= 0, "drift_deg_s must be >= 0");
  require(blink_rate_per_min >= 0, "blink_rate_per_min must be >= 0");
  require(blink_mean_ms > 0, "blink_mean_ms must be > 0");
  require(target_error_deg >= 0, "target_error_deg must be >= 0");
  require(calibration_drift_deg_per_min >= 0, "calibration_drift_deg_per_min must be >= 0");
  require(click_after_ms > 0, "click_after_ms must be > 0");
  require(image_saliency_weight >= 0 && mesh_saliency_weight >= 0 &&
              image_saliency_weight + mesh_saliency_weight > 0,
          "image/mesh saliency weights must be >= 0 and not both 0");
  require(centre_bias >= 0 && centre_bias <= 1, "centre_bias must be in [0, 1]");
  require(centre_bias_sd_deg > 0 && centre_bias_sd_y_deg > 0,
          "centre_bias_sd_deg and centre_bias_sd_y_deg must be > 0");
  require(spectral_weight >= 0 && spectral_fine_weight >= 0 && fine_grained_weight >= 0 &&
              colour_weight >= 0 &&
              spectral_weight + spectral_fine_weight + fine_grained_weight + colour_weight > 0,
          "image-saliency channel weights must be >= 0 and not all 0");
  require(content_floor > 0, "content_floor must be > 0");
  require(selection_exponent > 0, "selection_exponent must be > 0");
  require(ior_radius_deg > 0 && ior_strength >= 0 && ior_decay_ms > 0,
          "ior_radius_deg and ior_decay_ms must be > 0, ior_strength >= 0");
  require(amplitude_scale_deg > 0, "amplitude_scale_deg must be > 0");
  require(plan_horizon_ms > 0, "plan_horizon_ms must be > 0");
  if (!attention_bias.empty()) {
    require(attention_bias.width > 0 && attention_bias.height > 0 &&
                attention_bias.values.size() == static_cast<std::size_t>(attention_bias.width) *
                                                    static_cast<std::size_t>(attention_bias.height),
            "attention_bias must hold width x height values");
  }
}

namespace {

// The fitted map and saccade parameters (see observer_population).
void apply_fitted_viewing(ObserverParams& p) {
  p.centre_bias_sd_deg = 4.73;
  p.centre_bias_sd_y_deg = 3.08;
  p.selection_exponent = 1.0;
  p.content_floor = 1e-3;
  // Channel weights as fitted (4, 14.06, 0.77, 2.08), scaled to sum 1.
  p.spectral_weight = 0.191;
  p.spectral_fine_weight = 0.673;
  p.fine_grained_weight = 0.037;
  p.colour_weight = 0.099;
  p.amplitude_scale_deg = 1.5;
}

}  // namespace

std::unique_ptr<VirtualObserver> make_rehearsal_observer(const DisplayGeometry& display,
                                                         std::uint64_t seed) {
  ObserverParams p;
  p.seed = seed;
  p.blink_rate_per_min = 0;
  p.drift_deg_s = 0;
  p.calibration_drift_deg_per_min = 0;
  p.target_error_deg = 0.1;
  return std::make_unique<VirtualObserver>(p, display);
}

std::vector<ObserverParams> observer_population(int count, std::uint64_t seed) {
  if (count < 0) throw InputError("observer population: count must be >= 0");
  std::vector<ObserverParams> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    std::mt19937_64 rng(splitmix64(seed * 0x100000001B3ULL + static_cast<std::uint64_t>(i)));
    std::normal_distribution<double> z(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    ObserverParams p;
    p.seed = splitmix64(rng());
    // Fixation durations and saccade lengths fitted to the scene-fixation
    // data (docs/observers.md, "Fitting"): median 233 ms and 3.7 degrees
    // through the paper's detector at 60 Hz, the humans' 232 ms and 3.75.
    p.fixation_mean_ms = std::clamp(260 + 35 * z(rng), 175.0, 375.0);
    p.fixation_sd_ms = 0.4 * p.fixation_mean_ms;
    p.noise_sd_deg = std::clamp(0.03 * std::exp(0.4 * z(rng)), 0.01, 0.08);
    p.drift_deg_s = std::clamp(0.2 * std::exp(0.4 * z(rng)), 0.05, 0.6);
    p.blink_rate_per_min = std::clamp(12 * std::exp(0.5 * z(rng)), 2.0, 40.0);
    // Landing error and slow drift decide validation (docs/observers.md:
    // calibrated so that 10-20 % fail the paper's 30 px rule).
    p.target_error_deg = std::clamp(0.21 * std::exp(0.55 * z(rng)), 0.03, 0.8);
    p.calibration_drift_deg_per_min = std::clamp(0.45 * std::exp(1.05 * z(rng)), 0.0, 4.0);
    // Where to look: centre bias, channel weights and selection fitted on
    // the odd-numbered half of the scene-fixation data (bench/observers/
    // fit_observers); the centre bias is drawn around the fitted 1.0.
    p.centre_bias = std::min(1.0, 0.8 + 0.4 * u(rng));
    apply_fitted_viewing(p);
    out.push_back(p);
  }
  return out;
}

// ---------------------------------------------------------------------------

struct VirtualObserver::Impl final : tracker::GazeSource {
  Impl(ObserverParams p, DisplayGeometry d, std::shared_ptr<AttentionMapCache> c)
      : params(std::move(p)),
        display(d),
        cache(c ? std::move(c) : std::make_shared<AttentionMapCache>()),
        rng(splitmix64(params.seed)),
        px_per_deg(display.pixels_per_degree_at_centre()) {
    params.validate();
    start_x = display.width_px / 2.0;
    start_y = display.height_px / 2.0;
    std::uniform_real_distribution<double> angle(0, 2 * M_PI);
    const double a = angle(rng);
    drift_dir_x = std::cos(a);
    drift_dir_y = std::sin(a);
  }

  ObserverParams params;
  DisplayGeometry display;
  std::shared_ptr<AttentionMapCache> cache;
  std::mt19937_64 rng;  // planning only (on_* calls)
  double px_per_deg;
  double start_x = 0, start_y = 0;
  double drift_dir_x = 1, drift_dir_y = 0;

  mutable std::mutex mutex;           // guards everything below
  std::vector<GazeSegment> segments;  // contiguous in time
  TimeUs drift_origin_us = -1;        // first event: the calibration drift starts
  bool armed = false;
  TimeUs click_at_us = 0;

  // --- evaluation (mutex held) ---

  const GazeSegment* segment_at(TimeUs t) const {
    auto it = std::upper_bound(segments.begin(), segments.end(), t,
                               [](TimeUs v, const GazeSegment& s) { return v < s.start_us; });
    if (it == segments.begin()) return nullptr;
    --it;
    return t < it->end_us ? &*it : nullptr;
  }

  // Noise-free planned position (blinks: where the eye was).
  void planned_position(TimeUs t, double& x, double& y) const {
    if (segments.empty() || t < segments.front().start_us) {
      x = start_x;
      y = start_y;
      return;
    }
    const GazeSegment* s = segment_at(t);
    if (s == nullptr) {  // after the plan: hold its last point
      const GazeSegment& last = segments.back();
      x = last.kind == GazeSegment::Kind::blink ? last.x0_px : last.x1_px;
      y = last.kind == GazeSegment::Kind::blink ? last.y0_px : last.y1_px;
      return;
    }
    const double span = static_cast<double>(s->end_us - s->start_us);
    const double tau = span > 0 ? static_cast<double>(t - s->start_us) / span : 1.0;
    const double w = s->kind == GazeSegment::Kind::saccade    ? minimum_jerk(tau)
                     : s->kind == GazeSegment::Kind::fixation ? tau
                                                              : 0.0;
    x = s->x0_px + w * (s->x1_px - s->x0_px);
    y = s->y0_px + w * (s->y1_px - s->y0_px);
  }

  tracker::ScreenPoint gaze_at(TimeUs t) override {
    const Point p = point_at(t);
    return {p.x_px, p.y_px};
  }

  Point point_at(TimeUs t) const {
    std::lock_guard lock(mutex);
    const GazeSegment* s = segment_at(t);
    if (s && s->kind == GazeSegment::Kind::blink) return {kNaNValue, kNaNValue};
    double x = 0, y = 0;
    planned_position(t, x, y);
    if (drift_origin_us >= 0 && t > drift_origin_us) {
      const double drift_px = params.calibration_drift_deg_per_min * px_per_deg *
                              static_cast<double>(t - drift_origin_us) / 60e6;
      x += drift_px * drift_dir_x;
      y += drift_px * drift_dir_y;
    }
    if (params.noise_sd_deg > 0) {
      double n1 = 0, n2 = 0;
      hashed_normals(params.seed, t, n1, n2);
      x += params.noise_sd_deg * px_per_deg * n1;
      y += params.noise_sd_deg * px_per_deg * n2;
    }
    return {x, y};
  }

  // --- planning ---

  // Cuts the plan at t: later segments go, a fixation in progress ends at t,
  // a saccade or blink in progress finishes. Returns where the new plan
  // starts and the eye's position there.
  TimeUs cut_plan(TimeUs t, double& x, double& y) {
    if (drift_origin_us < 0) drift_origin_us = t;
    while (!segments.empty() && segments.back().start_us >= t) segments.pop_back();
    TimeUs from = t;
    if (!segments.empty() && segments.back().end_us > t) {
      GazeSegment& s = segments.back();
      if (s.kind == GazeSegment::Kind::fixation) {
        planned_position(t, x, y);
        s.end_us = t;
        s.x1_px = x;
        s.y1_px = y;
        if (s.end_us <= s.start_us) segments.pop_back();
        return t;
      }
      from = s.end_us;
    } else if (!segments.empty()) {
      from = std::max(t, segments.back().end_us);
    }
    planned_position(from - 1, x, y);
    if (!segments.empty() && segments.back().kind == GazeSegment::Kind::blink) {
      x = segments.back().x0_px;
      y = segments.back().y0_px;
    }
    return from;
  }

  double fixation_duration_ms() {
    return std::max(60.0, gamma_draw(rng, params.fixation_mean_ms, params.fixation_sd_ms));
  }

  // A fixation at (x, y) from `t`, preceded by a blink with the probability
  // that the blink process fires within it. Returns its end.
  TimeUs add_fixation(TimeUs t, double x, double y, double duration_ms) {
    std::uniform_real_distribution<double> u(0, 1);
    const double blink_probability =
        1 - std::exp(-params.blink_rate_per_min / 60000.0 * duration_ms);
    if (u(rng) < blink_probability) {
      const double blink_ms = std::clamp(gamma_draw(rng, params.blink_mean_ms, 25.0), 80.0, 300.0);
      GazeSegment b;
      b.kind = GazeSegment::Kind::blink;
      b.start_us = t;
      b.end_us = t + ms_to_us(blink_ms);
      b.x0_px = b.x1_px = x;
      b.y0_px = b.y1_px = y;
      segments.push_back(b);
      t = b.end_us;
    }
    std::uniform_real_distribution<double> angle(0, 2 * M_PI);
    const double a = angle(rng);
    const double drift_px = params.drift_deg_s * px_per_deg * duration_ms / 1000.0;
    GazeSegment f;
    f.kind = GazeSegment::Kind::fixation;
    f.start_us = t;
    f.end_us = t + ms_to_us(duration_ms);
    f.x0_px = x;
    f.y0_px = y;
    f.x1_px = x + drift_px * std::cos(a);
    f.y1_px = y + drift_px * std::sin(a);
    segments.push_back(f);
    return f.end_us;
  }

  TimeUs add_saccade(TimeUs t, double x0, double y0, double x1, double y1) {
    GazeSegment s;
    s.kind = GazeSegment::Kind::saccade;
    s.amplitude_deg = display.angle_between_deg(x0, y0, x1, y1);
    const double duration_ms =
        params.saccade_ms_per_deg * s.amplitude_deg + params.saccade_intercept_ms;
    s.start_us = t;
    s.end_us = t + ms_to_us(duration_ms);
    s.x0_px = x0;
    s.y0_px = y0;
    s.x1_px = x1;
    s.y1_px = y1;
    segments.push_back(s);
    return s.end_us;
  }

  // Holds (x, y) until the horizon: sub-fixations with drift, each starting
  // back at (x, y) (microsaccades correct the drift).
  void hold(TimeUs t, TimeUs horizon, double x, double y) {
    while (t < horizon) t = add_fixation(t, x, y, fixation_duration_ms());
  }

  void look_at_target(ScreenPoint target, TimeUs now) {
    std::lock_guard lock(mutex);
    double x = 0, y = 0;
    TimeUs t = cut_plan(now, x, y);
    const TimeUs horizon = now + ms_to_us(params.plan_horizon_ms);
    const TimeUs saccade_at = now + ms_to_us(gamma_draw(rng, params.latency_mean_ms, 40.0));
    if (saccade_at > t) t = add_fixation(t, x, y, static_cast<double>(saccade_at - t) / 1000.0);
    std::normal_distribution<double> err(0.0, params.target_error_deg * px_per_deg);
    const double tx = target.x_px + err(rng), ty = target.y_px + err(rng);
    t = add_saccade(t, x, y, tx, ty);
    hold(t, horizon, tx, ty);
    armed = true;
    click_at_us = now + ms_to_us(params.click_after_ms);
  }

  void look_at_stimulus(const AttentionMaps& maps, ScreenPoint top_left, TimeUs now);
};

namespace {

// The image saliency: the weighted mean of the channels, max 1.
std::vector<double> image_saliency(const AttentionMaps& maps, const ObserverParams& p) {
  const std::size_t cells = static_cast<std::size_t>(maps.grid_width) * maps.grid_height;
  std::vector<double> out(cells, 0.0);
  const std::pair<const std::vector<float>*, double> channels[] = {
      {&maps.spectral, p.spectral_weight},
      {&maps.spectral_fine, p.spectral_fine_weight},
      {&maps.fine_grained, p.fine_grained_weight},
      {&maps.colour, p.colour_weight}};
  double peak = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    for (const auto& [values, weight] : channels)
      if (weight > 0 && values->size() == cells) out[c] += weight * (*values)[c];
    peak = std::max(peak, out[c]);
  }
  if (peak > 0) {
    for (double& v : out) v /= peak;
  }
  return out;
}

// The priority of every grid cell: normalised content saliency (plus a
// planted bias) times the centre bias.
std::vector<double> priority_map(const AttentionMaps& maps, const ObserverParams& p,
                                 const DisplayGeometry& display, ScreenPoint top_left,
                                 double px_per_deg) {
  const std::size_t cells = static_cast<std::size_t>(maps.grid_width) * maps.grid_height;
  std::vector<double> content(cells, 0.0);
  const bool has_mesh = !maps.mesh_saliency.empty() && p.mesh_saliency_weight > 0;
  const double wi = p.image_saliency_weight, wm = has_mesh ? p.mesh_saliency_weight : 0.0;
  const std::vector<double> image = image_saliency(maps, p);
  double peak = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    content[c] = wi * image[c] + (has_mesh ? wm * maps.mesh_saliency[c] : 0.0);
    peak = std::max(peak, content[c]);
  }
  if (peak > 0) {
    for (double& v : content) v /= peak;
  }
  const AttentionBias& bias = p.attention_bias;
  if (!bias.empty()) {
    const float bias_peak = *std::max_element(bias.values.begin(), bias.values.end());
    for (int gy = 0; gy < maps.grid_height; ++gy) {
      for (int gx = 0; gx < maps.grid_width; ++gx) {
        const double u = (gx + 0.5) * maps.cell_px / maps.image_width;
        const double v = (gy + 0.5) * maps.cell_px / maps.image_height;
        const int bx = std::clamp(static_cast<int>(u * bias.width), 0, bias.width - 1);
        const int by = std::clamp(static_cast<int>(v * bias.height), 0, bias.height - 1);
        const float b = bias.values[static_cast<std::size_t>(by) * bias.width + bx];
        if (bias_peak > 0)
          content[static_cast<std::size_t>(gy) * maps.grid_width + gx] +=
              bias.weight * b / bias_peak;
      }
    }
  }
  const double cx = display.width_px / 2.0, cy = display.height_px / 2.0;
  const double sd_x = p.centre_bias_sd_deg * px_per_deg, sd_y = p.centre_bias_sd_y_deg * px_per_deg;
  std::vector<double> priority(cells);
  for (int gy = 0; gy < maps.grid_height; ++gy) {
    for (int gx = 0; gx < maps.grid_width; ++gx) {
      const double x = top_left.x_px + (gx + 0.5) * maps.cell_px - cx;
      const double y = top_left.y_px + (gy + 0.5) * maps.cell_px - cy;
      const double centre = std::exp(-0.5 * (x * x / (sd_x * sd_x) + y * y / (sd_y * sd_y)));
      const std::size_t c = static_cast<std::size_t>(gy) * maps.grid_width + gx;
      // A small floor keeps blank areas reachable (people do look there).
      priority[c] = (p.content_floor + content[c]) * ((1 - p.centre_bias) + p.centre_bias * centre);
    }
  }
  return priority;
}

}  // namespace

std::vector<double> selection_map(const AttentionMaps& maps, const ObserverParams& params,
                                  const DisplayGeometry& display, ScreenPoint top_left) {
  params.validate();
  std::vector<double> out =
      priority_map(maps, params, display, top_left, display.pixels_per_degree_at_centre());
  double peak = 0;
  for (double& v : out) {
    v = std::pow(v, params.selection_exponent);
    peak = std::max(peak, v);
  }
  if (peak > 0) {
    for (double& v : out) v /= peak;
  }
  return out;
}

void VirtualObserver::Impl::look_at_stimulus(const AttentionMaps& maps, ScreenPoint top_left,
                                             TimeUs now) {
  const std::vector<double> priority = priority_map(maps, params, display, top_left, px_per_deg);
  std::lock_guard lock(mutex);
  armed = false;
  double x = 0, y = 0;
  TimeUs t = cut_plan(now, x, y);
  const TimeUs horizon = now + ms_to_us(params.plan_horizon_ms);
  const int gw = maps.grid_width, gh = maps.grid_height;
  const double cell = maps.cell_px;
  std::vector<double> inhibition(priority.size(), 0.0);
  const double ior_sd_cells = params.ior_radius_deg * px_per_deg / cell;
  const int reach = static_cast<int>(std::ceil(3 * ior_sd_cells));
  TimeUs inhibition_time = t;
  const auto inhibit = [&](double fx, double fy, TimeUs at) {
    const double decay =
        std::exp(-static_cast<double>(at - inhibition_time) / (params.ior_decay_ms * 1000.0));
    for (double& v : inhibition) v *= decay;
    inhibition_time = at;
    const double gx = (fx - top_left.x_px) / cell - 0.5, gy = (fy - top_left.y_px) / cell - 0.5;
    const int x0 = static_cast<int>(std::floor(gx)), y0 = static_cast<int>(std::floor(gy));
    for (int yy = std::max(0, y0 - reach); yy <= std::min(gh - 1, y0 + reach); ++yy) {
      for (int xx = std::max(0, x0 - reach); xx <= std::min(gw - 1, x0 + reach); ++xx) {
        const double d2 = (xx - gx) * (xx - gx) + (yy - gy) * (yy - gy);
        inhibition[static_cast<std::size_t>(yy) * gw + xx] +=
            std::exp(-d2 / (2 * ior_sd_cells * ior_sd_cells));
      }
    }
  };
  std::vector<double> weight(priority.size());
  std::vector<double> chance(priority.size());  // priority^selection_exponent, once
  for (std::size_t c = 0; c < priority.size(); ++c)
    chance[c] = std::pow(priority[c], params.selection_exponent);
  std::uniform_real_distribution<double> u(0, 1);
  // The first fixation continues where the eye is (the cross).
  t = add_fixation(t, x, y, fixation_duration_ms());
  inhibit(x, y, t);
  while (t < horizon) {
    double total = 0;
    for (int gy = 0; gy < gh; ++gy) {
      for (int gx = 0; gx < gw; ++gx) {
        const std::size_t c = static_cast<std::size_t>(gy) * gw + gx;
        const double dx = top_left.x_px + (gx + 0.5) * cell - x;
        const double dy = top_left.y_px + (gy + 0.5) * cell - y;
        const double amplitude_deg = std::sqrt(dx * dx + dy * dy) / px_per_deg;
        const double w = chance[c] * std::exp(-params.ior_strength * inhibition[c] -
                                              amplitude_deg / params.amplitude_scale_deg);
        total += w;
        weight[c] = total;  // cumulative
      }
    }
    const double pick = u(rng) * total;
    const std::size_t c = static_cast<std::size_t>(
        std::lower_bound(weight.begin(), weight.end(), pick) - weight.begin());
    const std::size_t chosen = std::min(c, weight.size() - 1);
    const double nx = top_left.x_px + (static_cast<double>(chosen % gw) + u(rng)) * cell;
    const double ny = top_left.y_px + (static_cast<double>(chosen / gw) + u(rng)) * cell;
    const double tx = std::clamp(nx, top_left.x_px, top_left.x_px + maps.image_width - 1.0);
    const double ty = std::clamp(ny, top_left.y_px, top_left.y_px + maps.image_height - 1.0);
    t = add_saccade(t, x, y, tx, ty);
    x = tx;
    y = ty;
    t = add_fixation(t, x, y, fixation_duration_ms());
    inhibit(x, y, t);
  }
}

// ---------------------------------------------------------------------------

VirtualObserver::VirtualObserver(ObserverParams params, DisplayGeometry display,
                                 std::shared_ptr<AttentionMapCache> cache)
    : impl_(std::make_shared<Impl>(std::move(params), display, std::move(cache))) {}

VirtualObserver::~VirtualObserver() = default;

std::shared_ptr<tracker::GazeSource> VirtualObserver::gaze() {
  return impl_;
}

void VirtualObserver::on_target(ScreenPoint target, TimeUs t) {
  impl_->look_at_target(target, t);
}

void VirtualObserver::on_fixation_cross(ScreenPoint centre, TimeUs t) {
  impl_->look_at_target(centre, t);
}

void VirtualObserver::on_stimulus(const fs::path& stimulus_png, const ScreenRect& drawn,
                                  TimeUs t) {
  // The maps of the image as drawn, so the observer plans in screen pixels.
  const auto maps =
      impl_->cache->get(stimulus_png, static_cast<int>(std::lround(drawn.width_px)),
                        static_cast<int>(std::lround(drawn.height_px)));
  impl_->look_at_stimulus(*maps, {drawn.x_px, drawn.y_px}, t);
}

void VirtualObserver::view(const AttentionMaps& maps, ScreenPoint top_left, TimeUs t) {
  impl_->look_at_stimulus(maps, top_left, t);
}

void VirtualObserver::on_blank(TimeUs t) {
  Impl& m = *impl_;
  std::lock_guard lock(m.mutex);
  m.armed = false;
  double x = 0, y = 0;
  const TimeUs from = m.cut_plan(t, x, y);
  m.hold(from, t + ms_to_us(m.params.plan_horizon_ms), x, y);
}

bool VirtualObserver::clicks_at(TimeUs t) {
  Impl& m = *impl_;
  std::lock_guard lock(m.mutex);
  if (!m.armed || t < m.click_at_us) return false;
  // Nobody clicks with closed eyes: wait for the blink to end.
  const GazeSegment* s = m.segment_at(t);
  if (s && s->kind == GazeSegment::Kind::blink) return false;
  m.armed = false;
  return true;
}

VirtualObserver::Point VirtualObserver::gaze_at(TimeUs t) const {
  return impl_->point_at(t);
}

std::vector<GazeSegment> VirtualObserver::plan(TimeUs from_us) const {
  std::lock_guard lock(impl_->mutex);
  std::vector<GazeSegment> out;
  for (const auto& s : impl_->segments) {
    if (s.end_us > from_us) out.push_back(s);
  }
  return out;
}

const ObserverParams& VirtualObserver::params() const {
  return impl_->params;
}

}  // namespace persuade::protocols
