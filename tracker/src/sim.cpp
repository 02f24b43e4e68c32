#include "persuade/tracker/sim.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"

namespace persuade::tracker {

// ---- gaze sources ----

void SteerableGaze::look_at(ScreenPoint target, TimeUs from_device_time_us) {
  std::lock_guard lock(mutex_);
  const TimeUs at = from_device_time_us + latency_us_;
  while (!moves_.empty() && moves_.back().at_us >= at) moves_.pop_back();
  moves_.push_back({at, target});
  // Keep the history short: moves far in the past are never asked for again.
  if (moves_.size() > 64) moves_.erase(moves_.begin(), moves_.begin() + 32);
}

ScreenPoint SteerableGaze::gaze_at(TimeUs device_time_us) {
  std::lock_guard lock(mutex_);
  ScreenPoint where = moves_.front().to;
  for (const auto& move : moves_) {
    if (move.at_us <= device_time_us) where = move.to;
  }
  return where;
}

std::shared_ptr<ScriptedGaze> ScriptedGaze::load(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(SourceLocation{file.string(), {}, {}}, "cannot open gaze script");
  auto script = std::make_shared<ScriptedGaze>();
  std::string line;
  std::int64_t line_number = 0;
  int col_t = -1, col_x = -1, col_y = -1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const auto fields = text::split(line, '\t');
    const SourceLocation where{file.string(), line_number, {}};
    if (col_t < 0) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const auto name = text::trim(fields[i]);
        if (name == "time_ms") col_t = static_cast<int>(i);
        if (name == "x_px") col_x = static_cast<int>(i);
        if (name == "y_px") col_y = static_cast<int>(i);
      }
      if (col_t < 0 || col_x < 0 || col_y < 0) {
        throw InputError(where, "gaze script header must name the columns time_ms, x_px, y_px");
      }
      continue;
    }
    const auto need = static_cast<std::size_t>(std::max({col_t, col_x, col_y}));
    if (fields.size() <= need) {
      throw InputError(where, "expected at least " + std::to_string(need + 1) + " fields, got " +
                                  std::to_string(fields.size()));
    }
    auto number = [&](int col, const char* name) {
      const auto v = text::parse_double(text::trim(fields[static_cast<std::size_t>(col)]));
      if (!v || !std::isfinite(*v)) {
        throw InputError(SourceLocation{file.string(), line_number, col + 1},
                         std::string(name) + ": expected a number, got '" +
                             std::string(fields[static_cast<std::size_t>(col)]) + "'");
      }
      return *v;
    };
    const auto t = static_cast<TimeUs>(std::llround(number(col_t, "time_ms") * 1000.0));
    if (!script->times_us_.empty() && t < script->times_us_.back()) {
      throw InputError(SourceLocation{file.string(), line_number, col_t + 1},
                       "time_ms goes backwards");
    }
    script->times_us_.push_back(t);
    script->points_.push_back({number(col_x, "x_px"), number(col_y, "y_px")});
  }
  if (script->times_us_.empty()) {
    throw InputError(SourceLocation{file.string(), line_number, {}}, "gaze script has no rows");
  }
  return script;
}

ScreenPoint ScriptedGaze::gaze_at(TimeUs t) {
  const auto it = std::upper_bound(times_us_.begin(), times_us_.end(), t);
  if (it == times_us_.begin()) return points_.front();
  if (it == times_us_.end()) return points_.back();
  const auto i = static_cast<std::size_t>(it - times_us_.begin());
  const double span = static_cast<double>(times_us_[i] - times_us_[i - 1]);
  const double f = span > 0 ? static_cast<double>(t - times_us_[i - 1]) / span : 1.0;
  return {points_[i - 1].x_px + f * (points_[i].x_px - points_[i - 1].x_px),
          points_[i - 1].y_px + f * (points_[i].y_px - points_[i - 1].y_px)};
}

WanderingGaze::WanderingGaze(int width_px, int height_px, std::uint64_t seed)
    : width_px_(width_px), height_px_(height_px), rng_(seed) {
  current_ = {width_px / 2.0, height_px / 2.0};
}

ScreenPoint WanderingGaze::gaze_at(TimeUs t) {
  std::lock_guard lock(mutex_);
  std::uniform_real_distribution<double> ux(0.05 * width_px_, 0.95 * width_px_);
  std::uniform_real_distribution<double> uy(0.05 * height_px_, 0.95 * height_px_);
  std::uniform_int_distribution<TimeUs> duration(250'000, 600'000);
  while (t >= segment_end_us_) {
    segment_end_us_ += duration(rng_);
    current_ = {ux(rng_), uy(rng_)};
  }
  return current_;
}

// ---- virtual eye ----

VirtualEye::VirtualEye(int width_px, int height_px, EyeDistortion distortion, double noise_px,
                       double loss_probability, std::uint64_t seed,
                       std::vector<ScreenPoint> five_points)
    : width_px_(width_px),
      height_px_(height_px),
      distortion_(distortion),
      noise_px_(noise_px),
      loss_probability_(loss_probability),
      rng_(seed),
      five_points_(five_points.empty() ? tracker_five_points(width_px, height_px)
                                       : std::move(five_points)) {
  // Until the first 5-point calibration the tracker uses the inverse of the
  // linear part of the camera model, as if calibrated once long ago.
  const double c = std::cos(distortion_.rotation_rad), s = std::sin(distortion_.rotation_rad);
  const double k = distortion_.camera_scale, o = distortion_.camera_offset;
  const double hw = width_px_ / 2.0, hh = height_px_ / 2.0;
  // camera = o + k R n, n = ((x-hw)/hw, (y-hh)/hh)  =>  n = R^T (camera - o) / k
  a_[1] = hw * c / k;
  a_[2] = hw * s / k;
  a_[0] = hw - o * (a_[1] + a_[2]);
  b_[1] = -hh * s / k;
  b_[2] = hh * c / k;
  b_[0] = hh - o * (b_[1] + b_[2]);
}

TrackerPoint VirtualEye::camera_of(ScreenPoint gaze) const {
  const double u = (gaze.x_px - width_px_ / 2.0) / (width_px_ / 2.0);
  const double v = (gaze.y_px - height_px_ / 2.0) / (height_px_ / 2.0);
  const double r2 = u * u + v * v;
  const double k = distortion_.strength;
  const double du = u + k * (distortion_.cubic * u * u * u + distortion_.radial * u * r2 +
                             distortion_.cross * u * v);
  const double dv = v + k * (distortion_.cubic * v * v * v + distortion_.radial * v * r2 +
                             0.5 * distortion_.cross * u * v);
  const double c = std::cos(distortion_.rotation_rad), s = std::sin(distortion_.rotation_rad);
  return {distortion_.camera_offset + distortion_.camera_scale * (c * du - s * dv),
          distortion_.camera_offset + distortion_.camera_scale * (s * du + c * dv)};
}

TrackerPoint VirtualEye::apply_affine(TrackerPoint cam) const {
  return {a_[0] + a_[1] * cam.x + a_[2] * cam.y, b_[0] + b_[1] * cam.x + b_[2] * cam.y};
}

TrackerPoint VirtualEye::tracker_space_of(ScreenPoint gaze) const {
  return apply_affine(camera_of(gaze));
}

std::optional<TrackerPoint> VirtualEye::sample(ScreenPoint gaze) {
  // NaN gaze: the eye is closed (a blink); the tracker loses the pupil.
  if (!std::isfinite(gaze.x_px) || !std::isfinite(gaze.y_px)) return std::nullopt;
  if (loss_probability_ > 0 && uniform_(rng_) < loss_probability_) return std::nullopt;
  if (noise_px_ > 0) {
    gaze.x_px += noise_px_ * normal_(rng_);
    gaze.y_px += noise_px_ * normal_(rng_);
  }
  return tracker_space_of(gaze);
}

void VirtualEye::command(std::uint8_t byte, ScreenPoint gaze) {
  if (byte == commands_.enter_calibration) {
    calibrating_ = true;
    selected_ = -1;
    captured_.assign(five_points_.size(), std::nullopt);
    return;
  }
  if (!calibrating_) return;
  if (byte >= commands_.select_point_base &&
      byte < commands_.select_point_base + five_points_.size()) {
    selected_ = byte - commands_.select_point_base;
    return;
  }
  if (byte == commands_.accept_point && selected_ >= 0 && std::isfinite(gaze.x_px) &&
      std::isfinite(gaze.y_px)) {
    // The tracker averages a short burst of camera samples.
    TrackerPoint sum{};
    const int n = 10;
    for (int i = 0; i < n; ++i) {
      ScreenPoint g = gaze;
      g.x_px += noise_px_ * normal_(rng_);
      g.y_px += noise_px_ * normal_(rng_);
      const TrackerPoint cam = camera_of(g);
      sum.x += cam.x / n;
      sum.y += cam.y / n;
    }
    captured_[static_cast<std::size_t>(selected_)] = sum;
    if (std::all_of(captured_.begin(), captured_.end(),
                    [](const auto& c) { return c.has_value(); })) {
      fit_affine();
      calibrating_ = false;
      ++calibrations_;
    }
  }
}

void VirtualEye::fit_affine() {
  // Least squares for out = p0 + p1 cx + p2 cy over the captured points
  // (3x3 normal equations solved by Cramer's rule; 5 well-spread points).
  double m[3][3]{}, rx[3]{}, ry[3]{};
  for (std::size_t i = 0; i < five_points_.size(); ++i) {
    const double row[3] = {1.0, captured_[i]->x, captured_[i]->y};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m[r][c] += row[r] * row[c];
      rx[r] += row[r] * five_points_[i].x_px;
      ry[r] += row[r] * five_points_[i].y_px;
    }
  }
  auto det3 = [](const double q[3][3]) {
    return q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1]) -
           q[0][1] * (q[1][0] * q[2][2] - q[1][2] * q[2][0]) +
           q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0]);
  };
  const double d = det3(m);
  if (std::fabs(d) < 1e-12) return;  // degenerate capture: keep the old mapping
  for (int col = 0; col < 3; ++col) {
    double mx[3][3], my[3][3];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        mx[r][c] = c == col ? rx[r] : m[r][c];
        my[r][c] = c == col ? ry[r] : m[r][c];
      }
    }
    a_[col] = det3(mx) / d;
    b_[col] = det3(my) / d;
  }
}

// ---- the sim: backend ----

SimTracker::SimTracker(SimConfig config, Clock& clock, std::shared_ptr<GazeSource> gaze)
    : config_(std::move(config)),
      clock_(clock),
      gaze_(gaze ? std::move(gaze)
                 : std::make_shared<WanderingGaze>(config_.width_px, config_.height_px,
                                                   config_.seed)),
      eye_(config_.width_px, config_.height_px, config_.distortion, config_.noise_px,
           config_.loss_probability, config_.seed),
      period_us_(static_cast<TimeUs>(std::llround(1e6 / config_.rate_hz))) {
  config_.format.validate();
}

void SimTracker::start() {
  std::lock_guard lock(mutex_);
  if (running_) return;
  running_ = true;
  start_host_us_ = clock_.now_us();
  next_index_ = 0;
  stats_ = {};
  messages_.push_back({0, start_host_us_, "tracker_start sim"});
}

void SimTracker::stop() {
  std::lock_guard lock(mutex_);
  running_ = false;
}

TimeUs SimTracker::device_time_now_us() const {
  return clock_.now_us() - start_host_us_;
}

std::size_t SimTracker::pull(std::span<TrackerSample> out) {
  std::lock_guard lock(mutex_);
  if (!running_) return 0;
  const TimeUs now = clock_.now_us() - start_host_us_;
  const int wx = config_.format.word_of(WordRole::x), wy = config_.format.word_of(WordRole::y);
  const int wp = config_.format.word_of(WordRole::pupil);
  const int ws = config_.format.word_of(WordRole::sequence);
  std::size_t n = 0;
  while (n < out.size()) {
    const auto device_us =
        static_cast<TimeUs>(std::llround(static_cast<double>(next_index_) * 1e6 / config_.rate_hz));
    if (device_us > now) break;
    TrackerSample& s = out[n++];
    s = TrackerSample{};
    s.gaze.index = next_index_;
    s.gaze.device_time_us = device_us;
    s.gaze.host_time_us = start_host_us_ + device_us;
    s.word_count = static_cast<std::uint8_t>(config_.format.word_count());
    const auto reading = eye_.sample(gaze_->gaze_at(device_us));
    if (reading) {
      // Quantise through the record words exactly as the device would.
      if (wx >= 0) s.words[wx] = encode_iscan_word(reading->x, config_.format.is_signed(wx));
      if (wy >= 0) s.words[wy] = encode_iscan_word(reading->y, config_.format.is_signed(wy));
      if (wp >= 0) s.words[wp] = encode_iscan_word(config_.pupil, config_.format.is_signed(wp));
    }
    if (ws >= 0) s.words[ws] = static_cast<std::uint16_t>(next_index_ % 16384);
    s.gaze.raw_x = wx >= 0 ? config_.format.value(wx, s.words[wx]) : kNaN;
    s.gaze.raw_y = wy >= 0 ? config_.format.value(wy, s.words[wy]) : kNaN;
    s.gaze.pupil = wp >= 0 ? config_.format.value(wp, s.words[wp]) : kNaN;
    if (!reading) {
      s.gaze.flags |= kSampleTrackLost;
      ++stats_.track_lost;
    }
    ++next_index_;
    ++stats_.records;
  }
  return n;
}

std::vector<Message> SimTracker::pull_messages() {
  std::lock_guard lock(mutex_);
  std::vector<Message> out;
  out.swap(messages_);
  return out;
}

void SimTracker::send_command(std::uint8_t byte) {
  std::lock_guard lock(mutex_);
  if (!running_) throw RunError("sim: tracker is not started");
  const TimeUs now = clock_.now_us() - start_host_us_;
  eye_.command(byte, gaze_->gaze_at(now));
}

Capabilities SimTracker::capabilities() const {
  Capabilities c;
  c.backend = "sim";
  c.nominal_rate_hz = config_.rate_hz;
  c.format = config_.format;
  c.has_pupil = config_.format.word_of(WordRole::pupil) >= 0;
  c.accepts_calibration_commands = true;
  c.realtime = true;
  c.reconnects = false;
  return c;
}

TrackerStats SimTracker::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace persuade::tracker
