// The Open Gaze API emulator (gazepoint_emulator.hpp).
#include "persuade/tracker/gazepoint_emulator.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <vector>

#include "persuade/core/error.hpp"
#include "persuade/tracker/gazepoint_protocol.hpp"
#include "persuade/tracker/sim.hpp"

namespace persuade::tracker {

namespace {

std::string f5(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.5f", v);
  return buf;
}

// The REC fields a client can ask for, and the ones this server reports.
const std::set<std::string, std::less<>> kKnownEnables = {
    "ENABLE_SEND_DATA",       "ENABLE_SEND_COUNTER",     "ENABLE_SEND_TIME",
    "ENABLE_SEND_POG_FIX",    "ENABLE_SEND_PUPIL_LEFT",  "ENABLE_SEND_PUPIL_RIGHT",
    "ENABLE_SEND_POG_LEFT",   "ENABLE_SEND_POG_RIGHT",   "ENABLE_SEND_POG_BEST"};

}  // namespace

struct GazepointEmulator::Impl {
  GazepointEmulatorConfig config;
  Clock& clock;
  std::unique_ptr<TcpListener> listener;
  int port = 0;
  int client = -1;
  std::shared_ptr<GazeSource> gaze;
  std::unique_ptr<VirtualEye> eye;
  std::mt19937_64 rng;
  mutable std::mutex mutex;
  GazepointEmulatorSummary summary;
  GazepointEmulatorSummary local;
  std::string out;
  OpenGazeParser commands;

  // Per connection.
  std::set<std::string, std::less<>> enabled;
  bool streaming = false;

  // The server's calibration.
  std::vector<ScreenPoint> cal_points;  // fractions of the screen
  bool custom_points = false;
  double cal_delay_s = 0.5, cal_timeout_s = 1.0;
  bool calibrating = false;
  std::size_t cal_point = 0;
  TimeUs cal_point_start_us = 0;
  bool cal_point_announced = false;
  std::vector<ScreenPoint> cal_captured;  // gaze (px) at each capture
  double last_mean_error_px = 0;
  int last_valid_points = 0;

  // Fixation bookkeeping for FPOGS/FPOGD/FPOGID.
  ScreenPoint fixation_at{kNaN, kNaN};
  double fixation_start_s = 0;
  std::int64_t fixation_id = 0;
  double clock_offset_s = 0;  // accumulated clock jumps

  Impl(GazepointEmulatorConfig c, Clock& clk)
      : config(std::move(c)),
        clock(clk),
        gaze(config.gaze
                 ? config.gaze
                 : std::make_shared<WanderingGaze>(config.width_px, config.height_px, config.seed)),
        rng(config.seed) {
    default_points();
    make_eye();
  }

  void default_points() {
    cal_points.clear();
    for (const auto& p : tracker_five_points(config.width_px, config.height_px))
      cal_points.push_back({p.x_px / config.width_px, p.y_px / config.height_px});
  }

  void make_eye() {
    std::vector<ScreenPoint> px;
    for (const auto& p : cal_points) px.push_back({p.x_px * config.width_px, p.y_px * config.height_px});
    eye = std::make_unique<VirtualEye>(config.width_px, config.height_px, EyeDistortion{},
                                       config.noise_px, 0.0, config.seed + 1, px);
  }

  void publish(std::int64_t dropped) {
    std::lock_guard lock(mutex);
    summary = local;
    summary.port = port;
    summary.bytes_dropped = dropped;
  }

  void close_client() {
    if (client < 0) return;
    // Read what the client sent, so closing sends FIN (not RST, which
    // could discard records still in the client's receive queue).
    char sink[512];
    while (::recv(client, sink, sizeof sink, MSG_DONTWAIT) > 0) {
    }
    ::shutdown(client, SHUT_WR);
    ::close(client);
    client = -1;
    streaming = false;
  }

  // ---- answering commands ----

  void ack(std::string_view id, const std::string& attributes) {
    out += "<ACK ID=\"" + std::string(id) + "\"" + (attributes.empty() ? "" : " " + attributes) +
           " />\r\n";
  }
  void nack(std::string_view id) { out += "<NACK ID=\"" + std::string(id) + "\" />\r\n"; }

  std::string product() const {
    if (!config.product.empty()) return config.product;
    return config.rate_hz > 60 ? "GP3HD" : "GP3";
  }

  void on_command(const OpenGazeElement& e, TimeUs stream_us) {
    const std::string_view id = e.id();
    const std::string_view* state = e.find("STATE");
    const bool on = state != nullptr && *state == "1";
    if (e.tag == "SET") {
      if (kKnownEnables.count(id) != 0) {
        if (on)
          enabled.emplace(id);
        else
          enabled.erase(std::string(id));
        if (id == "ENABLE_SEND_DATA") {
          streaming = on;
          if (on) local.started = true;
        }
        ack(id, "STATE=\"" + std::string(on ? "1" : "0") + "\"");
      } else if (id == "CALIBRATE_SHOW") {
        ack(id, "STATE=\"" + std::string(on ? "1" : "0") + "\"");
      } else if (id == "CALIBRATE_START") {
        if (on) start_calibration(stream_us);
        ack(id, "STATE=\"" + std::string(on ? "1" : "0") + "\"");
      } else if (id == "CALIBRATE_DELAY" || id == "CALIBRATE_TIMEOUT") {
        const auto v = e.number("VALUE");
        if (!v || *v < 0 || *v > 60) {
          nack(id);
          return;
        }
        (id == "CALIBRATE_DELAY" ? cal_delay_s : cal_timeout_s) = *v;
        ack(id, "VALUE=\"" + f5(*v) + "\"");
      } else if (id == "CALIBRATE_CLEAR") {
        cal_points.clear();
        custom_points = true;
        ack(id, "PTS=\"0\"");
      } else if (id == "CALIBRATE_RESET") {
        default_points();
        custom_points = false;
        ack(id, "PTS=\"" + std::to_string(cal_points.size()) + "\"");
      } else if (id == "CALIBRATE_ADDPOINT") {
        const auto x = e.number("X"), y = e.number("Y");
        if (!x || !y || *x < 0 || *x > 1 || *y < 0 || *y > 1 || cal_points.size() >= 7) {
          nack(id);
          return;
        }
        cal_points.push_back({*x, *y});
        ack(id, "PTS=\"" + std::to_string(cal_points.size()) + "\"");
      } else {
        nack(id);
      }
      return;
    }
    if (e.tag != "GET") return;
    if (kKnownEnables.count(id) != 0) {
      ack(id, "STATE=\"" + std::string(enabled.count(id) ? "1" : "0") + "\"");
    } else if (id == "PRODUCT_ID") {
      ack(id, "VALUE=\"" + product() + "\"");
    } else if (id == "SCREEN_SIZE") {
      ack(id, "X=\"0\" Y=\"0\" WIDTH=\"" + std::to_string(config.width_px) + "\" HEIGHT=\"" +
                  std::to_string(config.height_px) + "\"");
    } else if (id == "CALIBRATE_RESULT_SUMMARY") {
      ack(id, "AVE_ERROR=\"" + f5(last_mean_error_px) + "\" VALID_POINTS=\"" +
                  std::to_string(last_valid_points) + "\"");
    } else if (id == "CALIBRATE_DELAY" || id == "CALIBRATE_TIMEOUT") {
      ack(id, "VALUE=\"" + f5(id == "CALIBRATE_DELAY" ? cal_delay_s : cal_timeout_s) + "\"");
    } else {
      nack(id);
    }
  }

  /// Reads and answers what the client sent; false when it has gone.
  bool service(TimeUs stream_us) {
    if (client < 0) return false;
    std::uint8_t buf[1024];
    for (;;) {
      const ssize_t n = ::recv(client, buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) {
        commands.feed(std::span<const std::uint8_t>(buf, static_cast<std::size_t>(n)),
                      [&](const OpenGazeElement& e) { on_command(e, stream_us); });
        continue;
      }
      if (n == 0) return false;
      return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR;
    }
  }

  // ---- calibration ----

  void start_calibration(TimeUs stream_us) {
    if (cal_points.size() < 3) return;  // the fit needs three points
    make_eye();  // the new points; a fresh calibration
    eye->command(IscanCommands{}.enter_calibration, {kNaN, kNaN});
    calibrating = true;
    cal_point = 0;
    cal_point_start_us = stream_us;
    cal_point_announced = false;
    cal_captured.assign(cal_points.size(), {kNaN, kNaN});
  }

  /// CAL records due at stream time `t` (before that slot's REC).
  void calibration_step(TimeUs t) {
    if (!calibrating) return;
    const IscanCommands cmd;
    const auto point_us = static_cast<TimeUs>(std::llround((cal_delay_s + cal_timeout_s) * 1e6));
    const ScreenPoint p = cal_points[cal_point];
    if (!cal_point_announced) {
      out += "<CAL ID=\"CALIB_START_PT\" PT=\"" + std::to_string(cal_point + 1) + "\" CALX=\"" +
             f5(p.x_px) + "\" CALY=\"" + f5(p.y_px) + "\" />\r\n";
      cal_point_announced = true;
      eye->command(static_cast<std::uint8_t>(cmd.select_point_base + cal_point), {kNaN, kNaN});
    }
    if (t - cal_point_start_us < point_us) return;
    const ScreenPoint looked = gaze->gaze_at(t);
    eye->command(cmd.accept_point, looked);
    cal_captured[cal_point] = looked;
    out += "<CAL ID=\"CALIB_RESULT_PT\" PT=\"" + std::to_string(cal_point + 1) + "\" CALX=\"" +
           f5(p.x_px) + "\" CALY=\"" + f5(p.y_px) + "\" />\r\n";
    ++cal_point;
    cal_point_start_us = t;
    cal_point_announced = false;
    if (cal_point < cal_points.size()) return;
    calibrating = false;
    ++local.calibrations;
    // The result: the calibrated estimate of each point where the eye was
    // looking at its capture (both eyes alike: one virtual eye).
    std::string rec = "<CAL ID=\"CALIB_RESULT\"";
    double sum = 0;
    int valid = 0;
    const double w = config.width_px, h = config.height_px;
    for (std::size_t i = 0; i < cal_points.size(); ++i) {
      const std::string n = std::to_string(i + 1);
      const ScreenPoint c = cal_points[i];
      const bool ok = std::isfinite(cal_captured[i].x_px) && std::isfinite(cal_captured[i].y_px);
      const TrackerPoint est = ok ? eye->tracker_space_of(cal_captured[i]) : TrackerPoint{0, 0};
      const std::string ex = f5(est.x / w), ey = f5(est.y / h), v = ok ? "1" : "0";
      rec += " CALX" + n + "=\"" + f5(c.x_px) + "\" CALY" + n + "=\"" + f5(c.y_px) + "\" LX" + n +
             "=\"" + ex + "\" LY" + n + "=\"" + ey + "\" LV" + n + "=\"" + v + "\" RX" + n +
             "=\"" + ex + "\" RY" + n + "=\"" + ey + "\" RV" + n + "=\"" + v + "\"";
      if (ok) {
        sum += std::hypot(est.x - c.x_px * w, est.y - c.y_px * h);
        ++valid;
      }
    }
    out += rec + " />\r\n";
    last_valid_points = valid;
    last_mean_error_px = valid ? sum / valid : 0;
  }

  // ---- records ----

  void append_record(std::int64_t index, double period_s, TimeUs t) {
    const ScreenPoint g = gaze->gaze_at(t);
    const auto reading = eye->sample(g);
    const double time_s = static_cast<double>(index) * period_s + clock_offset_s;
    std::string rec = "<REC";
    if (enabled.count("ENABLE_SEND_COUNTER")) rec += " CNT=\"" + std::to_string(index) + "\"";
    if (enabled.count("ENABLE_SEND_TIME")) rec += " TIME=\"" + f5(time_s) + "\"";
    const double x = reading ? reading->x / config.width_px : 0;
    const double y = reading ? reading->y / config.height_px : 0;
    if (enabled.count("ENABLE_SEND_POG_FIX")) {
      if (reading && !(std::hypot(x - fixation_at.x_px, y - fixation_at.y_px) < 0.02)) {
        fixation_at = {x, y};
        fixation_start_s = time_s;
        ++fixation_id;
      }
      rec += " FPOGX=\"" + f5(x) + "\" FPOGY=\"" + f5(y) + "\" FPOGS=\"" + f5(fixation_start_s) +
             "\" FPOGD=\"" + f5(time_s - fixation_start_s) + "\" FPOGID=\"" +
             std::to_string(fixation_id) + "\" FPOGV=\"" + (reading ? "1" : "0") + "\"";
    }
    for (const char side : {'L', 'R'}) {
      const std::string key = side == 'L' ? "ENABLE_SEND_PUPIL_LEFT" : "ENABLE_SEND_PUPIL_RIGHT";
      if (!enabled.count(key)) continue;
      const std::string s(1, side);
      rec += " " + s + "PCX=\"" + f5(0.5) + "\" " + s + "PCY=\"" + f5(0.5) + "\" " + s +
             "PD=\"" + f5(reading ? 24.0 : 0.0) + "\" " + s + "PS=\"" + f5(1.0) + "\" " + s +
             "PV=\"" + (reading ? "1" : "0") + "\"";
    }
    out += rec + " />\r\n";
  }

  void write_out(std::int64_t& dropped) {
    std::size_t done = 0;
    while (client >= 0 && done < out.size()) {
      const ssize_t n = ::send(client, out.data() + done, out.size() - done, MSG_NOSIGNAL);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        pollfd p{client, POLLOUT, 0};
        if (::poll(&p, 1, 100) > 0 && (p.revents & POLLOUT) != 0) continue;
      }
      break;
    }
    dropped += static_cast<std::int64_t>(out.size() - done);
    out.clear();
  }
};

GazepointEmulator::GazepointEmulator(GazepointEmulatorConfig config, Clock& clock) {
  if (!(config.rate_hz > 0 && config.rate_hz <= 10000)) {
    throw InputError("--rate: expected 0 < rate <= 10000 Hz");
  }
  if (config.width_px <= 0 || config.height_px <= 0) {
    throw InputError("--width/--height: the screen size must be positive");
  }
  impl_ = std::make_unique<Impl>(std::move(config), clock);
  impl_->listener = std::make_unique<TcpListener>(impl_->config.address);
  impl_->port = impl_->listener->port();
  impl_->publish(0);
}

GazepointEmulator::~GazepointEmulator() {
  impl_->close_client();
}

int GazepointEmulator::port() const {
  return impl_->port;
}

GazepointEmulatorSummary GazepointEmulator::summary() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->summary;
}

GazepointEmulatorSummary GazepointEmulator::run() {
  Impl& m = *impl_;
  const GazepointEmulatorConfig& c = m.config;
  const double period_s = 1.0 / c.rate_hz;
  const double period_us = 1e6 / c.rate_hz;
  const std::int64_t total =
      c.seconds > 0 ? static_cast<std::int64_t>(std::llround(c.seconds * c.rate_hz)) : -1;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uniform_int_distribution<int> garbage_length(1, 16);
  std::uniform_int_distribution<int> garbage_byte(33, 126);  // printable, no whitespace

  std::int64_t index = 0;
  TimeUs anchor = -1;  // clock time of slot 0
  TimeUs reopen_at = -1;
  std::size_t hangup_next = 0, jump_next = 0;
  bool previous_truncated = false;
  std::int64_t dropped = 0;
  HostPort bound{c.address.host, m.port};

  // Slots that pass while nobody receives them: the counter moves on.
  const auto skip_to_now = [&](TimeUs now) {
    if (anchor < 0) return;
    const auto due = static_cast<std::int64_t>(static_cast<double>(now - anchor) / period_us);
    const std::int64_t target = total >= 0 ? std::min(due, total) : due;
    if (target > index) {
      m.local.records_during_hangup += target - index;
      m.local.records_generated += target - index;
      index = target;
    }
  };

  while (!stop_.load(std::memory_order_acquire) && (total < 0 || index < total)) {
    const TimeUs now = m.clock.now_us();
    if (m.client < 0) {
      if (!m.listener) {  // hung up: nothing listens until the fault is over
        if (now < reopen_at) {
          m.clock.sleep_until_us(std::min(reopen_at, now + 20'000));
          continue;
        }
        m.listener = std::make_unique<TcpListener>(bound);
      }
      m.client = m.listener->accept_client(20);
      if (m.client >= 0) {
        ++m.local.connections;
        m.enabled.clear();
        m.streaming = false;
        m.commands = OpenGazeParser{};
        previous_truncated = false;
      } else {
        skip_to_now(m.clock.now_us());
      }
      m.publish(dropped);
      continue;
    }
    if (!m.streaming) {
      // Answer the handshake in real time (the clock may be a lock-step
      // one that only moves once the stream runs).
      pollfd p{m.client, POLLIN, 0};
      ::poll(&p, 1, 20);
      const TimeUs stream_now = anchor >= 0 ? now - anchor : 0;
      const bool open = m.service(stream_now);
      m.write_out(dropped);
      if (!open) {
        m.close_client();
        continue;
      }
      if (m.streaming && anchor < 0) anchor = m.clock.now_us();
      // Slots that passed without a receiving client are never sent late.
      skip_to_now(m.clock.now_us());
      m.publish(dropped);
      continue;
    }
    const auto stream_time = static_cast<TimeUs>(std::llround(static_cast<double>(index) * period_us));
    m.clock.sleep_until_us(anchor + stream_time);
    // Commands written before this slot's deadline act before its record
    // (the lock-step rule, lockstep.hpp).
    if (!m.service(stream_time)) {
      m.close_client();
      continue;
    }
    if (!m.streaming) {
      m.write_out(dropped);
      continue;
    }
    if (hangup_next < c.faults.hangups.size() &&
        stream_time >= c.faults.hangups[hangup_next].at_us) {
      const TimedFault& h = c.faults.hangups[hangup_next++];
      m.write_out(dropped);
      m.listener.reset();  // first: a reconnect right after the close is refused
      m.close_client();
      ++m.local.hangups;
      reopen_at = m.clock.now_us() + h.duration_us;
      previous_truncated = false;
      continue;
    }
    while (jump_next < c.faults.jumps.size() && stream_time >= c.faults.jumps[jump_next].at_us) {
      m.clock_offset_s += static_cast<double>(c.faults.jumps[jump_next++].duration_us) * 1e-6;
      ++m.local.clock_jumps;
    }
    bool stalled = false;
    for (const auto& s : c.faults.stalls) {
      if (stream_time >= s.at_us && stream_time < s.at_us + s.duration_us) stalled = true;
    }
    ++m.local.records_generated;
    m.calibration_step(stream_time);
    if (stalled) {
      ++m.local.records_stalled;
      ++index;
      previous_truncated = false;
      m.write_out(dropped);
      continue;
    }
    if (!previous_truncated && c.faults.garbage_probability > 0 &&
        uniform(m.rng) < c.faults.garbage_probability) {
      // Never '<' (it would open an element) and never whitespace (a
      // delimiter would split the run in two).
      const int n = garbage_length(m.rng);
      std::string g;
      for (int i = 0; i < n; ++i) {
        char b = static_cast<char>(garbage_byte(m.rng));
        if (b == '<') b = '#';
        g += b;
      }
      m.out.insert(0, g);  // before the CAL records and the REC of this slot
      m.local.garbage_bytes += n;
      ++m.local.garbage_runs;
    }
    const std::size_t record_at = m.out.size();
    m.append_record(index, period_s, stream_time);
    const bool truncate = c.faults.truncate_probability > 0 &&
                          uniform(m.rng) < c.faults.truncate_probability &&
                          (total < 0 || index + 1 < total);
    if (truncate) {
      // Cut before the "/>": the next element's '<' shows it short.
      const std::size_t length = m.out.size() - record_at - 4;  // " />\r\n" minus one
      std::uniform_int_distribution<std::size_t> cut(1, length);
      m.out.resize(record_at + cut(m.rng));
      ++m.local.records_truncated;
    } else {
      ++m.local.records_sent;
    }
    m.local.last_counter = index;
    m.write_out(dropped);
    previous_truncated = truncate;
    ++index;
    if ((index & 63) == 0) m.publish(dropped);
  }
  m.write_out(dropped);
  m.listener.reset();  // the server is gone: a reconnect is refused
  // Let the client read the last records before the connection closes.
  if (m.client >= 0) {
    ::shutdown(m.client, SHUT_WR);
    pollfd p{m.client, POLLIN, 0};
    char sink[512];
    for (int i = 0; i < 50 && ::poll(&p, 1, 20) >= 0; ++i) {
      if ((p.revents & POLLIN) != 0 && ::recv(m.client, sink, sizeof sink, MSG_DONTWAIT) == 0) break;
    }
    ::close(m.client);
    m.client = -1;
  }
  m.publish(dropped);
  return summary();
}

}  // namespace persuade::tracker
