// The Pupil Capture stand-in (pupil_emulator.hpp).
#include "persuade/tracker/pupil_emulator.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <thread>
#include <vector>

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"
#include "persuade/tracker/pupil_protocol.hpp"
#include "persuade/tracker/sim.hpp"

namespace persuade::tracker {

namespace {

constexpr int kRealTimePollMs = 20;

std::string endpoint(const std::string& host, int port) {
  return "tcp://" + host + ":" + (port == 0 ? std::string("*") : std::to_string(port));
}

int bound_port(zmq::socket_t& s) {
  const std::string last = s.get(zmq::sockopt::last_endpoint);
  const auto colon = last.rfind(':');
  return colon == std::string::npos ? 0 : std::stoi(last.substr(colon + 1));
}

std::string decimal(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace

std::int64_t pupil_gazes_published_by(TimeUs elapsed_us, double rate_hz, double world_rate_hz) {
  if (elapsed_us < 0) return 0;
  const double gp = 1e6 / rate_hz, wp = 1e6 / world_rate_hz;
  // The last world frame due by elapsed_us...
  auto j = static_cast<std::int64_t>(std::floor(static_cast<double>(elapsed_us) / wp)) + 1;
  while (j > 0 && std::llround(static_cast<double>(j) * wp) > elapsed_us) --j;
  if (j == 0) return 0;  // frame 1 is the first one sent
  const TimeUs frame_us = std::llround(static_cast<double>(j) * wp);
  // ...carries every gaze due by its time.
  auto k = static_cast<std::int64_t>(std::floor(static_cast<double>(frame_us) / gp)) + 1;
  while (k > 0 && std::llround(static_cast<double>(k) * gp) > frame_us) --k;
  return k + 1;
}

struct PupilEmulator::Impl {
  PupilEmulatorConfig config;
  Clock& clock;
  zmq::context_t context{1};
  std::optional<zmq::socket_t> remote, xpub, backbone_in;
  int remote_port = 0, sub_port = 0, pub_port = 0;
  std::shared_ptr<GazeSource> gaze;
  std::unique_ptr<VirtualEye> eye;
  std::mt19937_64 rng;
  mutable std::mutex mutex;
  PupilEmulatorSummary summary, local;
  std::string surface_topic;
  std::multiset<std::string> subscriptions;  // topics the XPUB reported

  // Pupil time = time_base_s + (clock - clock_origin) + jumps.
  double time_base_s = 0;
  TimeUs clock_origin_us = 0;
  double jump_offset_s = 0;

  Impl(PupilEmulatorConfig c, Clock& clk)
      : config(std::move(c)),
        clock(clk),
        gaze(config.gaze
                 ? config.gaze
                 : std::make_shared<WanderingGaze>(config.width_px, config.height_px, config.seed)),
        eye(std::make_unique<VirtualEye>(config.width_px, config.height_px, EyeDistortion{},
                                         config.noise_px, 0.0, config.seed + 1)),
        rng(config.seed),
        surface_topic(std::string(kPupilSurfacePrefix) + config.surface),
        time_base_s(config.pupil_time_s),
        clock_origin_us(clk.now_us()) {}

  double pupil_time(TimeUs clock_us) const {
    return time_base_s + static_cast<double>(clock_us - clock_origin_us) * 1e-6 + jump_offset_s;
  }

  void bind_all() {
    const std::string& host = config.address.host;
    const auto open = [&](zmq::socket_type type, int port, const char* what) {
      zmq::socket_t s(context, type);
      s.set(zmq::sockopt::linger, 0);
      try {
        s.bind(endpoint(host, port));
      } catch (const zmq::error_t& e) {
        throw RunError(host + ":" + std::to_string(port) + ": cannot listen for " + what + " (" +
                       e.what() + ")");
      }
      return s;
    };
    remote.emplace(open(zmq::socket_type::rep, remote_port > 0 ? remote_port : config.address.port,
                        "Pupil Remote"));
    xpub.emplace(open(zmq::socket_type::xpub, sub_port, "the IPC backbone (SUB_PORT)"));
    backbone_in.emplace(open(zmq::socket_type::sub, pub_port, "the IPC backbone (PUB_PORT)"));
    backbone_in->set(zmq::sockopt::subscribe, "");
    remote_port = bound_port(*remote);
    sub_port = bound_port(*xpub);
    pub_port = bound_port(*backbone_in);
    subscriptions.clear();
  }

  void close_all() {
    // What was published goes out first (linger), as from a closing
    // Pupil Capture; a client then sees the connection drop.
    if (xpub) xpub->set(zmq::sockopt::linger, 1000);
    remote.reset();
    xpub.reset();
    backbone_in.reset();
    subscriptions.clear();
  }

  bool subscribed_to(std::string_view topic) const {
    for (const std::string& s : subscriptions) {
      if (topic.substr(0, s.size()) == s) return true;
    }
    return false;
  }

  void publish_summary() {
    std::lock_guard lock(mutex);
    summary = local;
    summary.remote_port = remote_port;
    summary.sub_port = sub_port;
    summary.pub_port = pub_port;
  }

  // ---- Pupil Remote ----

  std::string answer(const std::vector<zmq::message_t>& request) {
    const std::string first = request.empty() ? "" : request[0].to_string();
    if (first.rfind("notify.", 0) == 0) {
      if (request.size() != 2) return "Notification malformed.";
      ++local.notifications;
      return "Notification received.";
    }
    if (request.size() != 1) return "Unknown command.";
    if (first == "SUB_PORT") return std::to_string(sub_port);
    if (first == "PUB_PORT") return std::to_string(pub_port);
    if (first == "t") return decimal(pupil_time(clock.now_us()), 6);
    if (first.rfind("T ", 0) == 0) {
      const auto t = text::parse_double(std::string_view(first).substr(2));
      if (!t) return "Invalid time.";
      time_base_s += *t - pupil_time(clock.now_us());
      return "Timesync successful.";
    }
    if (first == "v") return "3.5.1 (persuade emulator)";
    if (first == "R" || first.rfind("R ", 0) == 0 || first == "r" || first == "C" ||
        first == "c")
      return "OK";
    return "Unknown command.";
  }

  /// Answers pending requests, takes subscription changes and drains what
  /// clients published; waits up to wait_ms for the first event.
  void service(int wait_ms) {
    if (!remote) {
      if (wait_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
      return;
    }
    std::vector<zmq::pollitem_t> items = {{remote->handle(), 0, ZMQ_POLLIN, 0},
                                          {xpub->handle(), 0, ZMQ_POLLIN, 0},
                                          {backbone_in->handle(), 0, ZMQ_POLLIN, 0}};
    zmq::poll(items, std::chrono::milliseconds(wait_ms));
    std::vector<zmq::message_t> frames;
    while (zmq::recv_multipart(*remote, std::back_inserter(frames), zmq::recv_flags::dontwait)) {
      const std::string reply = answer(frames);
      remote->send(zmq::buffer(reply), zmq::send_flags::dontwait);
      ++local.requests;
      frames.clear();
    }
    zmq::message_t m;
    while (xpub->recv(m, zmq::recv_flags::dontwait)) {
      const std::string s = m.to_string();
      if (s.empty()) continue;
      const std::string topic = s.substr(1);
      if (s[0] == 1) {
        subscriptions.insert(topic);
        if (std::string_view(surface_topic).substr(0, topic.size()) == topic)
          ++local.subscriptions;
      } else if (s[0] == 0) {
        if (const auto it = subscriptions.find(topic); it != subscriptions.end())
          subscriptions.erase(it);
      }
    }
    while (zmq::recv_multipart(*backbone_in, std::back_inserter(frames),
                               zmq::recv_flags::dontwait)) {
      frames.clear();
    }
  }

  // ---- the stream ----

  void send(const std::string& topic, const std::string& payload) {
    xpub->send(zmq::buffer(topic), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    xpub->send(zmq::buffer(payload), zmq::send_flags::dontwait);
  }

  PupilSurfaceGaze make_gaze(std::int64_t index, TimeUs stream_us, TimeUs clock_us) {
    const ScreenPoint looked = gaze->gaze_at(stream_us);
    const auto reading = eye->sample(looked);
    std::uniform_real_distribution<double> confidence(0.85, 1.0);
    PupilSurfaceGaze g;
    g.counter = index;
    g.timestamp = pupil_time(clock_us);
    if (reading) {
      g.x = reading->x / config.width_px;
      g.y = 1.0 - reading->y / config.height_px;  // surface origin: bottom-left
      g.confidence = confidence(rng);
    } else {  // a blink: the detector's confidence collapses
      g.x = 0.5;
      g.y = 0.5;
      g.confidence = 0.05;
    }
    g.on_surf = g.x >= 0 && g.x <= 1 && g.y >= 0 && g.y <= 1;
    return g;
  }

  void publish_gaze_datum(const PupilSurfaceGaze& g) {
    if (!subscribed_to("gaze.3d.01.")) return;
    // The screen seen by the world camera: its middle half.
    send("gaze.3d.01.", pack_pupil_gaze_datum(0.25 + 0.5 * g.x, 0.25 + 0.5 * g.y, g.confidence,
                                              g.timestamp));
  }

  void publish_garbage() {
    std::string payload;
    if (local.garbage_runs % 2 == 0) {  // no msgpack at all: 0xc1 is never used
      std::uniform_int_distribution<int> length(1, 16), byte(0, 255);
      payload.assign(1, static_cast<char>(0xc1));
      const int n = length(rng);
      for (int i = 1; i < n; ++i) payload += static_cast<char>(byte(rng));
    } else {  // msgpack, but a string where a map belongs
      payload = "\xa5hello";
    }
    send(surface_topic, payload);
    ++local.garbage_runs;
    local.garbage_bytes += static_cast<std::int64_t>(payload.size());
  }

  /// One world frame: the gazes batched since the last one.
  void publish_frame(std::vector<PupilSurfaceGaze>& batch, TimeUs clock_us) {
    const FaultPlan& f = config.faults;
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    if (f.garbage_probability > 0 && uniform(rng) < f.garbage_probability) publish_garbage();
    std::string payload =
        pack_pupil_surface_message(config.surface, pupil_time(clock_us), batch, true);
    const auto gazes = static_cast<std::int64_t>(batch.size());
    if (f.truncate_probability > 0 && uniform(rng) < f.truncate_probability) {
      std::uniform_int_distribution<std::size_t> cut(1, payload.size() - 1);
      payload.resize(cut(rng));
      ++local.messages_truncated;
      local.records_truncated += gazes;
    } else {
      ++local.messages_sent;
      local.records_sent += gazes;
    }
    if (!batch.empty()) local.last_counter = batch.back().counter;
    send(surface_topic, payload);
    batch.clear();
  }
};

PupilEmulator::PupilEmulator(PupilEmulatorConfig config, Clock& clock) {
  if (!(config.rate_hz > 0 && config.rate_hz <= 10000))
    throw InputError("--rate: expected 0 < rate <= 10000 Hz");
  if (!(config.world_rate_hz > 0 && config.world_rate_hz <= config.rate_hz))
    throw InputError("--world-rate: expected 0 < world rate <= the gaze rate");
  if (config.width_px <= 0 || config.height_px <= 0)
    throw InputError("--width/--height: the screen size must be positive");
  if (config.surface.empty()) throw InputError("--surface: the surface needs a name");
  impl_ = std::make_unique<Impl>(std::move(config), clock);
  impl_->bind_all();
  impl_->publish_summary();
}

PupilEmulator::~PupilEmulator() = default;

int PupilEmulator::port() const {
  return impl_->remote_port;
}

PupilEmulatorSummary PupilEmulator::summary() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->summary;
}

PupilEmulatorSummary PupilEmulator::run() {
  Impl& m = *impl_;
  const PupilEmulatorConfig& c = m.config;
  const double gaze_us = 1e6 / c.rate_hz, world_us = 1e6 / c.world_rate_hz;
  const std::int64_t total =
      c.seconds > 0 ? static_cast<std::int64_t>(std::llround(c.seconds * c.rate_hz)) : -1;
  std::int64_t index = 0, frame = 1;  // frame 0 would carry nothing
  TimeUs anchor = -1, reopen_at = -1;
  std::size_t hangup_next = 0, jump_next = 0;
  std::vector<PupilSurfaceGaze> batch;

  // Before a client subscribes: answer requests in real time.
  while (!stop_.load(std::memory_order_acquire) && anchor < 0) {
    m.service(kRealTimePollMs);
    if (m.subscribed_to(m.surface_topic)) {
      anchor = m.clock.now_us();
      m.local.started = true;
    }
    m.publish_summary();
  }
  while (!stop_.load(std::memory_order_acquire) && (total < 0 || index < total)) {
    const TimeUs gaze_at = std::llround(static_cast<double>(index) * gaze_us);
    const TimeUs frame_at = std::llround(static_cast<double>(frame) * world_us);
    const bool gaze_first = gaze_at <= frame_at;  // a frame carries the gaze due with it
    const TimeUs stream_us = gaze_first ? gaze_at : frame_at;
    const TimeUs clock_us = anchor + stream_us;
    m.clock.sleep_until_us(clock_us);
    if (reopen_at >= 0 && m.clock.now_us() >= reopen_at) {
      m.bind_all();
      reopen_at = -1;
    }
    m.service(0);  // requests sent before this event act before it
    if (hangup_next < c.faults.hangups.size() && stream_us >= c.faults.hangups[hangup_next].at_us) {
      m.close_all();  // clients see the connection drop; reconnects are refused
      ++m.local.hangups;
      reopen_at = m.clock.now_us() + c.faults.hangups[hangup_next++].duration_us;
    }
    while (jump_next < c.faults.jumps.size() && stream_us >= c.faults.jumps[jump_next].at_us) {
      m.jump_offset_s += static_cast<double>(c.faults.jumps[jump_next++].duration_us) * 1e-6;
      ++m.local.clock_jumps;
    }
    bool stalled = false;
    for (const auto& s : c.faults.stalls) {
      if (stream_us >= s.at_us && stream_us < s.at_us + s.duration_us) stalled = true;
    }
    const bool listening = m.remote.has_value() && m.subscribed_to(m.surface_topic);
    if (gaze_first) {
      ++m.local.records_generated;
      const PupilSurfaceGaze g = m.make_gaze(index, stream_us, clock_us);
      if (!listening) {
        ++m.local.records_during_hangup;
      } else if (stalled) {
        ++m.local.records_stalled;
      } else {
        batch.push_back(g);
        m.publish_gaze_datum(g);
      }
      ++index;
    } else {
      if (!listening) {  // the client went away after they were batched
        m.local.records_during_hangup += static_cast<std::int64_t>(batch.size());
        batch.clear();
      }
      if (listening && !stalled) m.publish_frame(batch, clock_us);
      ++frame;
    }
    if ((index & 63) == 0) m.publish_summary();
  }
  if (!batch.empty() && m.xpub && m.subscribed_to(m.surface_topic))
    m.publish_frame(batch, m.clock.now_us());
  // Let the subscriber take the last messages before the sockets close.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
  while (std::chrono::steady_clock::now() < give_up && !stop_.load(std::memory_order_acquire))
    m.service(kRealTimePollMs);
  m.close_all();
  m.publish_summary();
  return summary();
}

}  // namespace persuade::tracker
