#include "persuade/tracker/calibration.hpp"

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "persuade/core/precision.hpp"
#include "persuade/core/text.hpp"
#include "persuade/tracker/sim.hpp"

namespace persuade::tracker {

using nlohmann::json;

// ---- the polynomial map ----

namespace {
void terms(double u, double v, double t[6]) {
  t[0] = 1;
  t[1] = u;
  t[2] = v;
  t[3] = u * v;
  t[4] = u * u;
  t[5] = v * v;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  double m = *mid;
  if (values.size() % 2 == 0) m = 0.5 * (m + *std::max_element(values.begin(), mid));
  return m;
}

std::string fmt1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}
std::string fmt2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}
}  // namespace

ScreenPoint QuadraticMap::apply(double raw_x, double raw_y) const {
  double t[6];
  terms((raw_x - centre_x) / scale, (raw_y - centre_y) / scale, t);
  ScreenPoint p;
  for (int k = 0; k < 6; ++k) {
    p.x_px += cx[k] * t[k];
    p.y_px += cy[k] * t[k];
  }
  return p;
}

std::string QuadraticMap::to_json() const {
  json j;
  j["type"] = "quadratic";
  j["centre"] = {centre_x, centre_y};
  j["scale"] = scale;
  j["cx"] = std::vector<double>(cx, cx + 6);
  j["cy"] = std::vector<double>(cy, cy + 6);
  return j.dump();
}

QuadraticMap QuadraticMap::from_json(std::string_view text, const SourceLocation& where) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(where, std::string("calibration: not valid JSON (") + e.what() + ")");
  }
  if (j.is_object() && j.contains("fit")) j = j["fit"];
  auto fail = [&](const std::string& what) { throw InputError(where, "calibration: " + what); };
  if (!j.is_object() || j.value("type", "") != "quadratic") {
    fail("expected an object with \"type\": \"quadratic\" (or a result with \"fit\")");
  }
  QuadraticMap m;
  try {
    const auto& c = j.at("centre");
    if (!c.is_array() || c.size() != 2) fail("\"centre\" must be [x, y]");
    m.centre_x = c[0].get<double>();
    m.centre_y = c[1].get<double>();
    m.scale = j.at("scale").get<double>();
    for (const char* key : {"cx", "cy"}) {
      const auto& a = j.at(key);
      if (!a.is_array() || a.size() != 6) fail(std::string("\"") + key + "\" must have 6 numbers");
      for (int k = 0; k < 6; ++k)
        (key[1] == 'x' ? m.cx : m.cy)[k] = a[static_cast<std::size_t>(k)].get<double>();
    }
  } catch (const json::exception& e) {
    fail(std::string("missing or mistyped field (") + e.what() + ")");
  }
  if (!(m.scale > 0) || !std::isfinite(m.scale)) fail("\"scale\" must be positive");
  return m;
}

QuadraticMap fit_quadratic_map(std::span<const TrackerPoint> raw,
                               std::span<const ScreenPoint> screen) {
  const auto n = static_cast<Eigen::Index>(raw.size());
  if (raw.size() != screen.size() || n < 6) {
    throw RunError("calibration fit needs at least 6 point pairs, got " + std::to_string(n));
  }
  QuadraticMap m;
  double sx = 0, sy = 0;
  for (const auto& p : raw) {
    sx += p.x;
    sy += p.y;
  }
  m.centre_x = sx / static_cast<double>(n);
  m.centre_y = sy / static_cast<double>(n);
  double spread = 0;
  for (const auto& p : raw)
    spread = std::max({spread, std::fabs(p.x - m.centre_x), std::fabs(p.y - m.centre_y)});
  m.scale = spread > 0 ? spread : 1.0;
  Eigen::MatrixXd a(n, 6);
  Eigen::VectorXd bx(n), by(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double t[6];
    const auto& p = raw[static_cast<std::size_t>(i)];
    terms((p.x - m.centre_x) / m.scale, (p.y - m.centre_y) / m.scale, t);
    for (int k = 0; k < 6; ++k) a(i, k) = t[k];
    bx(i) = screen[static_cast<std::size_t>(i)].x_px;
    by(i) = screen[static_cast<std::size_t>(i)].y_px;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 6) {
    throw RunError(
        "calibration fit is degenerate: the tracker reported nearly the same position "
        "for different points");
  }
  const Eigen::VectorXd px = qr.solve(bx), py = qr.solve(by);
  for (int k = 0; k < 6; ++k) {
    m.cx[k] = px(k);
    m.cy[k] = py(k);
  }
  return m;
}

bool usable_for_calibration(const GazeSample& s) {
  return (s.flags & kSampleTrackLost) == 0 && std::isfinite(s.raw_x) && std::isfinite(s.raw_y);
}

void apply_calibration(const QuadraticMap& map, TrackerSample& sample) {
  GazeSample& g = sample.gaze;
  if (!usable_for_calibration(g)) {
    g.x_px = g.y_px = kNaN;
    g.flags &= ~static_cast<std::uint32_t>(kSampleValid);
    return;
  }
  const ScreenPoint p = map.apply(g.raw_x, g.raw_y);
  g.x_px = p.x_px;
  g.y_px = p.y_px;
  g.flags |= kSampleValid;
}

std::string_view phase_name(CalibrationPhase phase) {
  switch (phase) {
    case CalibrationPhase::tracker_points:
      return "tracker_points";
    case CalibrationPhase::dense_points:
      return "dense_points";
    case CalibrationPhase::validation:
      return "validation";
    case CalibrationPhase::accepted:
      return "accepted";
    case CalibrationPhase::excluded:
      return "excluded";
  }
  return "?";
}

// ---- the session ----

CalibrationSession::CalibrationSession(CalibrationConfig config, Tracker* tracker)
    : config_(std::move(config)), tracker_(tracker) {
  const auto& d = config_.display;
  if (config_.tracker_points.empty())
    config_.tracker_points = tracker_five_points(d.width_px, d.height_px);
  if (config_.dense_points.empty())
    config_.dense_points = dense_thirteen_points(d.width_px, d.height_px);
  if (config_.dense_points.size() < 6)
    throw InputError("calibration: at least 6 dense points are needed");
  if (config_.validation_count < 1)
    throw InputError("calibration: at least 1 validation point is needed");
  if (!(config_.rate_hz > 0)) throw InputError("calibration: rate must be positive");
  validation_points_ = random_validation_points(d.width_px, d.height_px, config_.validation_count,
                                                config_.validation_seed);
  if (tracker_ != nullptr && !tracker_->capabilities().accepts_calibration_commands) {
    config_.send_tracker_commands = false;
  }
  if (tracker_ != nullptr && tracker_->capabilities().calibration_paced_by_tracker) {
    config_.tracker_paced = true;
  }
}

std::optional<TrackerCalibrationEvent> parse_tracker_calibration_message(std::string_view text) {
  TrackerCalibrationEvent e;
  const auto field = [&](std::string_view key) -> std::optional<double> {
    const std::string k = " " + std::string(key) + "=";
    const auto at = text.find(k);
    if (at == std::string_view::npos) return std::nullopt;
    const auto from = at + k.size();
    return text::parse_double(text.substr(from, text.find(' ', from) - from));
  };
  constexpr std::string_view point = "tracker_calibration_point ";
  constexpr std::string_view done = "tracker_calibration_point_done ";
  constexpr std::string_view result = "tracker_calibration_result ";
  if (text.substr(0, result.size()) == result) {
    e.kind = TrackerCalibrationEvent::Kind::result;
    e.result_json = std::string(text.substr(result.size()));
    if (!json::accept(e.result_json)) return std::nullopt;
    return e;
  }
  const bool is_point = text.substr(0, point.size()) == point;
  if (!is_point && text.substr(0, done.size()) != done) return std::nullopt;
  e.kind = is_point ? TrackerCalibrationEvent::Kind::point
                    : TrackerCalibrationEvent::Kind::point_done;
  const auto index = field("index");
  if (!index || *index < 0) return std::nullopt;
  e.index = static_cast<int>(*index);
  if (is_point) {
    const auto x = field("x_px"), y = field("y_px");
    if (!x || !y) return std::nullopt;
    e.target = {*x, *y};
  }
  return e;
}

TimeUs CalibrationSession::time_of(const TrackerSample& s) const {
  return config_.use_host_time ? s.gaze.host_time_us : s.gaze.device_time_us;
}

void CalibrationSession::send(std::uint8_t byte) {
  if (tracker_ != nullptr && config_.send_tracker_commands) tracker_->send_command(byte);
}

void CalibrationSession::begin(TimeUs now_us) {
  result_ = {};
  result_.attempts = 1;
  status_ = {};
  status_.attempt = 1;
  latest_time_us_ = std::max(latest_time_us_, now_us);
  send(config_.commands.enter_calibration);
  show(CalibrationPhase::tracker_points, 0, now_us);
  if (config_.tracker_paced) wait_for_tracker(now_us);
}

// A tracker-paced step 1 shows the screen centre until the tracker names its
// first point; without commands it cannot be started, so step 1 is the
// operator's business on the tracker and the session goes on to step 2.
void CalibrationSession::wait_for_tracker(TimeUs now_us) {
  if (!config_.send_tracker_commands) {
    show(CalibrationPhase::dense_points, 0, now_us);
    return;
  }
  status_.target = {config_.display.width_px / 2.0, config_.display.height_px / 2.0};
  status_.message = "waiting for the tracker's calibration";
}

void CalibrationSession::add_message(const Message& message) {
  if (!config_.tracker_paced || status_.phase != CalibrationPhase::tracker_points) return;
  const auto e = parse_tracker_calibration_message(message.text);
  if (!e) return;
  const TimeUs now = std::max(latest_time_us_, message.device_time_us);
  switch (e->kind) {
    case TrackerCalibrationEvent::Kind::point:
      status_.point_index = e->index;
      status_.points_total = std::max(status_.points_total, e->index + 1);
      status_.target = e->target;
      status_.message.clear();
      ++status_.target_serial;
      onset_us_ = now;
      break;
    case TrackerCalibrationEvent::Kind::point_done:
      status_.points_done = e->index + 1;
      onset_us_ = now;
      break;
    case TrackerCalibrationEvent::Kind::result:
      result_.tracker_result_json = e->result_json;
      status_.points_done = 0;
      show(CalibrationPhase::dense_points, 0, now);
      break;
  }
}

void CalibrationSession::restart(TimeUs now_us) {
  const int attempt = status_.attempt + 1;
  const std::uint64_t serial = status_.target_serial;
  result_.fit.reset();
  result_.dense.clear();
  result_.validation.clear();
  result_.accepted = false;
  result_.attempts = attempt;
  status_ = {};
  status_.attempt = attempt;
  status_.target_serial = serial;
  dense_raw_.clear();
  validation_queue_.clear();
  first_validation_pass_ = true;
  send(config_.commands.enter_calibration);
  show(CalibrationPhase::tracker_points, 0, now_us);
  if (config_.tracker_paced) wait_for_tracker(now_us);
}

void CalibrationSession::show(CalibrationPhase phase, int index, TimeUs now_us) {
  status_.phase = phase;
  status_.point_index = index;
  status_.waiting_for_samples = false;
  ++status_.target_serial;
  onset_us_ = now_us;
  retries_ = 0;
  switch (phase) {
    case CalibrationPhase::tracker_points:
      status_.points_total = static_cast<int>(config_.tracker_points.size());
      status_.target = config_.tracker_points[static_cast<std::size_t>(index)];
      if (!config_.tracker_paced)
        send(static_cast<std::uint8_t>(config_.commands.select_point_base + index));
      break;
    case CalibrationPhase::dense_points:
      status_.points_total = static_cast<int>(config_.dense_points.size());
      status_.target = config_.dense_points[static_cast<std::size_t>(index)];
      break;
    case CalibrationPhase::validation:
      status_.points_total = static_cast<int>(validation_points_.size());
      status_.target = validation_points_[static_cast<std::size_t>(index)];
      break;
    default:
      break;
  }
}

void CalibrationSession::add_samples(std::span<const TrackerSample> samples) {
  for (const auto& s : samples) {
    recent_.push_back(s);
    latest_time_us_ = std::max(latest_time_us_, time_of(s));
  }
  // Keep what a window can still need.
  const TimeUs keep_from = latest_time_us_ - config_.window_us - config_.settle_us - 2'000'000;
  while (!recent_.empty() && time_of(recent_.front()) < keep_from) recent_.pop_front();
  if (status_.waiting_for_samples && latest_time_us_ >= click_us_) finish_point();
  if (config_.tracker_paced && status_.phase == CalibrationPhase::tracker_points &&
      latest_time_us_ - onset_us_ > config_.tracker_timeout_us) {
    fail_attempt("the tracker's calibration reported nothing for " +
                 std::to_string(config_.tracker_timeout_us / 1'000'000) + " s");
  }
}

void CalibrationSession::click(TimeUs time_us) {
  if (status_.finished() || status_.waiting_for_samples) return;
  if (status_.phase == CalibrationPhase::tracker_points) {
    if (config_.tracker_paced) return;  // the tracker decides when a point is done
    send(config_.commands.accept_point);
    status_.points_done = status_.point_index + 1;
    if (status_.point_index + 1 < static_cast<int>(config_.tracker_points.size())) {
      show(CalibrationPhase::tracker_points, status_.point_index + 1, time_us);
    } else {
      status_.points_done = 0;
      show(CalibrationPhase::dense_points, 0, time_us);
    }
    return;
  }
  click_us_ = time_us;
  status_.waiting_for_samples = true;
  if (latest_time_us_ >= click_us_) finish_point();
}

CalibrationSession::Window CalibrationSession::window_for_click() const {
  Window w;
  const TimeUs from = std::max(onset_us_ + config_.settle_us, click_us_ - config_.window_us);
  for (const auto& s : recent_) {
    const TimeUs t = time_of(s);
    if (t < from || t > click_us_) continue;
    if (usable_for_calibration(s.gaze)) {
      w.usable.push_back(&s);
    } else {
      ++w.unusable;
    }
  }
  // Sample slots in the closed window [from, click]; never fewer than seen.
  const double slots =
      click_us_ >= from
          ? std::floor(static_cast<double>(click_us_ - from) * 1e-6 * config_.rate_hz + 1e-9) + 1
          : 0.0;
  w.expected = std::max(slots, static_cast<double>(w.usable.size()) + w.unusable);
  return w;
}

void CalibrationSession::point_unusable(int usable, int needed) {
  ++retries_;
  status_.waiting_for_samples = false;
  if (retries_ >= config_.max_point_retries) {
    fail_attempt("point " + std::to_string(status_.point_index + 1) + " of " +
                 std::string(phase_name(status_.phase)) + ": no usable samples in " +
                 std::to_string(retries_) + " tries");
    return;
  }
  status_.message = "point " + std::to_string(status_.point_index + 1) + ": only " +
                    std::to_string(usable) + " usable samples (need " + std::to_string(needed) +
                    "); look at the point and click again";
  onset_us_ = click_us_;
  ++status_.target_serial;
}

void CalibrationSession::finish_point() {
  const Window w = window_for_click();
  const int needed =
      std::max(3, static_cast<int>(std::ceil(config_.min_usable_fraction * w.expected)));
  if (static_cast<int>(w.usable.size()) < needed) {
    point_unusable(static_cast<int>(w.usable.size()), needed);
    return;
  }
  status_.waiting_for_samples = false;
  status_.message.clear();
  if (status_.phase == CalibrationPhase::dense_points) {
    finish_dense_point(w);
  } else if (status_.phase == CalibrationPhase::validation) {
    finish_validation_point(w);
  }
}

void CalibrationSession::finish_dense_point(const Window& w) {
  std::vector<double> xs, ys;
  for (const auto* s : w.usable) {
    xs.push_back(s->gaze.raw_x);
    ys.push_back(s->gaze.raw_y);
  }
  const double mx = median(xs), my = median(ys);
  std::vector<double> dist;
  for (std::size_t i = 0; i < xs.size(); ++i) dist.push_back(std::hypot(xs[i] - mx, ys[i] - my));
  const double limit = std::max(config_.outlier_floor, config_.outlier_k * 1.4826 * median(dist));
  DensePointResult r;
  r.index = status_.point_index;
  r.target = config_.dense_points[static_cast<std::size_t>(r.index)];
  r.samples_unusable = w.unusable;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (dist[i] > limit) {
      ++r.samples_rejected;
      continue;
    }
    r.raw_mean.x += xs[i];
    r.raw_mean.y += ys[i];
    ++r.samples_used;
  }
  r.raw_mean.x /= r.samples_used;
  r.raw_mean.y /= r.samples_used;
  result_.dense.push_back(r);
  dense_raw_.push_back(r.raw_mean);
  status_.points_done = static_cast<int>(result_.dense.size());
  if (status_.point_index + 1 < static_cast<int>(config_.dense_points.size())) {
    show(CalibrationPhase::dense_points, status_.point_index + 1, click_us_);
  } else {
    fit_and_start_validation();
  }
}

void CalibrationSession::fit_and_start_validation() {
  try {
    result_.fit = fit_quadratic_map(dense_raw_, config_.dense_points);
  } catch (const RunError& e) {
    fail_attempt(e.message());
    return;
  }
  const auto& d = config_.display;
  double sum = 0;
  result_.max_residual_px = result_.max_residual_deg = 0;
  for (auto& r : result_.dense) {
    r.fitted = result_.fit->apply(r.raw_mean.x, r.raw_mean.y);
    r.residual_px = std::hypot(r.fitted.x_px - r.target.x_px, r.fitted.y_px - r.target.y_px);
    r.residual_deg =
        d.angle_between_deg(r.fitted.x_px, r.fitted.y_px, r.target.x_px, r.target.y_px);
    sum += r.residual_px;
    result_.max_residual_px = std::max(result_.max_residual_px, r.residual_px);
    result_.max_residual_deg = std::max(result_.max_residual_deg, r.residual_deg);
  }
  result_.mean_residual_px = sum / static_cast<double>(result_.dense.size());
  result_.validation.assign(validation_points_.size(), {});
  for (std::size_t i = 0; i < validation_points_.size(); ++i) {
    result_.validation[i].index = static_cast<int>(i);
    result_.validation[i].target = validation_points_[i];
  }
  validation_queue_.clear();
  for (int i = 0; i < static_cast<int>(validation_points_.size()); ++i)
    validation_queue_.push_back(i);
  first_validation_pass_ = true;
  status_.points_done = 0;
  show(CalibrationPhase::validation, validation_queue_.front(), click_us_);
}

void CalibrationSession::finish_validation_point(const Window& w) {
  const auto& d = config_.display;
  auto& r = result_.validation[static_cast<std::size_t>(status_.point_index)];
  const bool redo = r.samples > 0;
  std::vector<ScreenPoint> px;
  for (const auto* s : w.usable) px.push_back(result_.fit->apply(s->gaze.raw_x, s->gaze.raw_y));
  ScreenPoint mean{};
  for (const auto& p : px) {
    mean.x_px += p.x_px / static_cast<double>(px.size());
    mean.y_px += p.y_px / static_cast<double>(px.size());
  }
  double s2s_px = 0, s2s_deg = 0, var_px = 0, var_deg = 0;
  for (std::size_t i = 0; i < px.size(); ++i) {
    var_px += std::pow(px[i].x_px - mean.x_px, 2) + std::pow(px[i].y_px - mean.y_px, 2);
    var_deg += std::pow(d.angle_between_deg(px[i].x_px, px[i].y_px, mean.x_px, mean.y_px), 2);
    if (i > 0) {
      s2s_px += std::pow(px[i].x_px - px[i - 1].x_px, 2) + std::pow(px[i].y_px - px[i - 1].y_px, 2);
      s2s_deg +=
          std::pow(d.angle_between_deg(px[i].x_px, px[i].y_px, px[i - 1].x_px, px[i - 1].y_px), 2);
    }
  }
  const auto n = static_cast<double>(px.size());
  r.mean = mean;
  r.samples = static_cast<int>(px.size());
  r.accuracy_px = std::hypot(mean.x_px - r.target.x_px, mean.y_px - r.target.y_px);
  r.accuracy_deg = d.angle_between_deg(mean.x_px, mean.y_px, r.target.x_px, r.target.y_px);
  r.rms_s2s_px = px.size() > 1 ? std::sqrt(s2s_px / (n - 1)) : 0;
  r.rms_s2s_deg = px.size() > 1 ? std::sqrt(s2s_deg / (n - 1)) : 0;
  r.sd_px = px.size() > 1 ? std::sqrt(var_px / (n - 1)) : 0;
  r.sd_deg = px.size() > 1 ? std::sqrt(var_deg / (n - 1)) : 0;
  std::vector<Degrees> as_px, as_deg;
  for (const auto& p : px) {
    as_px.push_back({p.x_px, p.y_px});
    as_deg.push_back(d.to_degrees(p.x_px, p.y_px));
  }
  r.bcea_px2 = px.size() > 2 ? precision_of(as_px).bcea : 0;
  r.bcea_deg2 = px.size() > 2 ? precision_of(as_deg).bcea : 0;
  r.data_loss = w.expected > 0 ? std::clamp(1.0 - n / w.expected, 0.0, 1.0) : 0.0;
  r.passed = r.accuracy_px <= config_.accept_px;
  if (redo) ++r.redos;
  validation_queue_.erase(validation_queue_.begin());
  next_validation_target();
}

void CalibrationSession::next_validation_target() {
  int done = 0;
  for (const auto& v : result_.validation) done += v.samples > 0 ? 1 : 0;
  status_.points_done = done;
  if (!validation_queue_.empty()) {
    show(CalibrationPhase::validation, validation_queue_.front(), click_us_);
    return;
  }
  // A full pass (or a round of redos) is complete: decide.
  std::vector<int> failing;
  for (const auto& v : result_.validation) {
    if (!v.passed) failing.push_back(v.index);
  }
  double sum_px = 0, sum_deg = 0;
  result_.max_accuracy_px = result_.max_accuracy_deg = 0;
  for (const auto& v : result_.validation) {
    sum_px += v.accuracy_px;
    sum_deg += v.accuracy_deg;
    result_.max_accuracy_px = std::max(result_.max_accuracy_px, v.accuracy_px);
    result_.max_accuracy_deg = std::max(result_.max_accuracy_deg, v.accuracy_deg);
  }
  result_.mean_accuracy_px = sum_px / static_cast<double>(result_.validation.size());
  result_.mean_accuracy_deg = sum_deg / static_cast<double>(result_.validation.size());
  if (failing.empty()) {
    result_.accepted = true;
    status_.phase = CalibrationPhase::accepted;
    status_.message = "validation passed: every point within " + fmt1(config_.accept_px) + " px";
    return;
  }
  for (int i : failing) {
    const auto& v = result_.validation[static_cast<std::size_t>(i)];
    if (v.redos >= config_.max_point_redos) {
      fail_attempt("validation point " + std::to_string(i + 1) + " off by " + fmt1(v.accuracy_px) +
                   " px (" + fmt2(v.accuracy_deg) + " deg) > " + fmt1(config_.accept_px) +
                   " px after " + std::to_string(v.redos) + " redos");
      return;
    }
  }
  validation_queue_ = failing;
  status_.message = std::to_string(failing.size()) + " validation point(s) outside " +
                    fmt1(config_.accept_px) + " px; redoing them";
  show(CalibrationPhase::validation, validation_queue_.front(), click_us_);
}

void CalibrationSession::fail_attempt(const std::string& reason) {
  if (status_.attempt >= config_.max_attempts) {
    result_.excluded = true;
    result_.accepted = false;
    result_.exclusion_reason =
        "calibration failed " + std::to_string(status_.attempt) + " times; last: " + reason;
    status_.phase = CalibrationPhase::excluded;
    status_.waiting_for_samples = false;
    status_.message = result_.exclusion_reason;
    return;
  }
  const TimeUs now = std::max(click_us_, latest_time_us_);
  restart(now);
  status_.message =
      "attempt " + std::to_string(status_.attempt - 1) + " failed (" + reason + "); starting again";
}

void CalibrationSession::redo_point(int index) {
  if (index < 0 || index >= static_cast<int>(validation_points_.size())) {
    throw InputError("calibration: validation point " + std::to_string(index) +
                     " does not exist (0.." + std::to_string(validation_points_.size() - 1) + ")");
  }
  if (status_.phase != CalibrationPhase::validation &&
      status_.phase != CalibrationPhase::accepted) {
    throw InputError("calibration: points can be redone only during or after validation");
  }
  if (std::find(validation_queue_.begin(), validation_queue_.end(), index) !=
      validation_queue_.end())
    return;
  validation_queue_.push_back(index);
  if (status_.phase == CalibrationPhase::accepted) {
    result_.accepted = false;
    show(CalibrationPhase::validation, index, latest_time_us_);
  }
}

std::string CalibrationResult::to_json(const DisplayGeometry& display) const {
  json j;
  j["accepted"] = accepted;
  j["excluded"] = excluded;
  if (excluded) j["exclusion_reason"] = exclusion_reason;
  j["attempts"] = attempts;
  j["display"] = display.to_string();
  if (fit) j["fit"] = json::parse(fit->to_json());
  json dense_points = json::array();
  for (const auto& r : dense) {
    dense_points.push_back({{"index", r.index},
                            {"target_px", {r.target.x_px, r.target.y_px}},
                            {"raw_mean", {r.raw_mean.x, r.raw_mean.y}},
                            {"fitted_px", {r.fitted.x_px, r.fitted.y_px}},
                            {"residual_px", r.residual_px},
                            {"residual_deg", r.residual_deg},
                            {"samples_used", r.samples_used},
                            {"samples_rejected", r.samples_rejected},
                            {"samples_unusable", r.samples_unusable}});
  }
  j["dense"] = dense_points;
  j["mean_residual_px"] = mean_residual_px;
  j["max_residual_px"] = max_residual_px;
  j["max_residual_deg"] = max_residual_deg;
  json val = json::array();
  for (const auto& v : validation) {
    val.push_back({{"index", v.index},
                   {"target_px", {v.target.x_px, v.target.y_px}},
                   {"mean_px", {v.mean.x_px, v.mean.y_px}},
                   {"accuracy_px", v.accuracy_px},
                   {"accuracy_deg", v.accuracy_deg},
                   {"rms_s2s_px", v.rms_s2s_px},
                   {"rms_s2s_deg", v.rms_s2s_deg},
                   {"sd_px", v.sd_px},
                   {"sd_deg", v.sd_deg},
                   {"bcea_px2", v.bcea_px2},
                   {"bcea_deg2", v.bcea_deg2},
                   {"data_loss", v.data_loss},
                   {"samples", v.samples},
                   {"redos", v.redos},
                   {"passed", v.passed}});
  }
  j["validation"] = val;
  if (!tracker_result_json.empty()) j["tracker_calibration"] = json::parse(tracker_result_json);
  j["mean_accuracy_px"] = mean_accuracy_px;
  j["max_accuracy_px"] = max_accuracy_px;
  j["mean_accuracy_deg"] = mean_accuracy_deg;
  j["max_accuracy_deg"] = max_accuracy_deg;
  return j.dump();
}

// ---- headless driver ----

void run_headless_calibration(CalibrationSession& session, Tracker& tracker, SteerableGaze& eye,
                              Clock& clock, const HeadlessRunOptions& options) {
  std::vector<TrackerSample> buffer(1024);
  TimeUs last_time = 0;
  const bool host = session.config().use_host_time;
  auto pump = [&] {
    for (;;) {
      const std::size_t n = tracker.pull(buffer);
      if (n == 0) break;
      for (std::size_t i = 0; i < n; ++i) {
        last_time =
            std::max(last_time, host ? buffer[i].gaze.host_time_us : buffer[i].gaze.device_time_us);
      }
      session.add_samples(std::span<const TrackerSample>(buffer.data(), n));
    }
    for (const Message& m : tracker.pull_messages()) session.add_message(m);
  };
  pump();
  session.begin(last_time);
  std::uint64_t serial = 0;
  TimeUs onset = last_time;
  while (!session.status().finished()) {
    const CalibrationStatus st = session.status();
    if (st.target_serial != serial) {
      serial = st.target_serial;
      onset = last_time;
      eye.look_at(options.aim ? options.aim(st) : st.target, last_time);
    }
    if (last_time > options.time_limit_us) {
      throw RunError("calibration did not finish within " +
                     std::to_string(options.time_limit_us / 1'000'000) + " s of device time");
    }
    // A tracker-paced step 1 advances on the tracker's events, not on clicks.
    const bool clicks_advance =
        !(st.phase == CalibrationPhase::tracker_points && session.config().tracker_paced);
    if (clicks_advance && !st.waiting_for_samples && last_time >= onset + options.dwell_us) {
      session.click(last_time);
      continue;
    }
    clock.sleep_until_us(clock.now_us() + options.step_us);
    pump();
  }
}

}  // namespace persuade::tracker
