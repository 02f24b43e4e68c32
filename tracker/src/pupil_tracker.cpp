// The pupil:// driver (pupil_tracker.hpp).
#include "persuade/tracker/pupil_tracker.hpp"

#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "atomic_stats.hpp"
#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"

namespace persuade::tracker {

namespace {

constexpr std::int64_t kSequenceModulus = 16384;
constexpr int kPollMs = 20;
constexpr int kTimeSyncTries = 5;

std::string fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string tcp_endpoint(const HostPort& a) {
  return "tcp://" + a.host + ":" + std::to_string(a.port);
}

// Whether this process may run threads on SCHED_FIFO at `priority`: tried
// on a throw-away thread, because libzmq aborts when it cannot apply the
// scheduling it was asked for to its I/O thread.
bool may_use_fifo(int priority) {
  int rc = -1;
  std::thread probe([&] {
    sched_param param{};
    param.sched_priority = priority;
    rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  });
  probe.join();
  return rc == 0;
}

// Connection events of the SUB socket, read on the acquisition thread.
class ConnectionMonitor final : public zmq::monitor_t {
 public:
  int connected = 0, disconnected = 0;
  void on_event_connected(const zmq_event_t&, const char*) override { ++connected; }
  void on_event_disconnected(const zmq_event_t&, const char*) override { ++disconnected; }
};

}  // namespace

struct PupilTracker::AtomicStats : AtomicTrackerStats {};

struct PupilTracker::Sockets {
  zmq::context_t context;
  zmq::socket_t remote, sub;
  ConnectionMonitor monitor;  // after sub: closed before it

  /// `fifo`: libzmq's I/O thread, which moves every message to the SUB
  /// socket, runs at the acquisition thread's priority (set before the
  /// first socket starts it).
  explicit Sockets(bool fifo) : context(make_context(fifo)) {
    remote = zmq::socket_t(context, zmq::socket_type::req);
    sub = zmq::socket_t(context, zmq::socket_type::sub);
  }

  static zmq::context_t make_context(bool fifo) {
    zmq::context_t c(1);
    if (fifo) {
      c.set(zmq::ctxopt::thread_sched_policy, SCHED_FIFO);
      c.set(zmq::ctxopt::thread_priority, 20);
    }
    return c;
  }
};

// The acquisition thread's state between messages.
struct PupilTracker::Stream {
  bool have_last = false;
  double first_ts = 0, last_ts = 0;
  std::int64_t last_counter = -1, next_index = 0;
  TimeUs last_host = 0, last_device = -1, offset_us = 0;
  bool after_reconnect = false;
  // Losses counted on this thread, published after each message.
  std::int64_t repeats = 0, jumps = 0;
};

IscanFormat pupil_format() {
  IscanFormat f;
  f.roles = {WordRole::x, WordRole::y, WordRole::confidence, WordRole::sequence};
  f.signed_mask = 0b0011;
  return f;
}

PupilTracker::PupilTracker(PupilConfig config, Clock& clock)
    : config_(std::move(config)),
      clock_(clock),
      name_(config_.address.text()),
      samples_(config_.queue_capacity),
      stats_(std::make_unique<AtomicStats>()) {
  if (!(config_.rate_hz > 0 && config_.rate_hz <= 10000))
    throw InputError("pupil: rate must be 0 < rate <= 10000 Hz");
  if (config_.width_px <= 0 || config_.height_px <= 0)
    throw InputError("pupil: the surface size must be positive");
  if (!(config_.confidence_threshold >= 0 && config_.confidence_threshold <= 1))
    throw InputError("pupil: the confidence threshold must be in [0, 1]");
}

PupilTracker::~PupilTracker() {
  stop();
}

void PupilTracker::post(TimeUs host_us, std::string text) {
  std::lock_guard lock(mutex_);
  messages_.push_back({last_device_us_.load(std::memory_order_relaxed), host_us, std::move(text)});
}

void PupilTracker::fail(std::string message) {
  {
    std::lock_guard lock(mutex_);
    failure_ = std::move(message);
  }
  failed_.store(true, std::memory_order_release);
}

std::string PupilTracker::request(const std::string& text) {
  zmq::socket_t& r = sockets_->remote;
  const auto silent = [&] {
    return RunError(name_ + ": Pupil Remote did not answer '" + text + "' within " +
                    std::to_string(config_.request_timeout_ms) +
                    " ms (is Pupil Capture running with Pupil Remote on this port?)");
  };
  if (!r.send(zmq::buffer(text), zmq::send_flags::none)) throw silent();
  zmq::message_t reply;
  if (!r.recv(reply, zmq::recv_flags::none)) throw silent();
  return reply.to_string();
}

void PupilTracker::start() {
  if (running_) return;
  // ZeroMQ never reports a refused connection (it retries): ask TCP first,
  // for the same one-line error as the other network trackers.
  open_tcp_port(config_.address, config_.connect_timeout_ms).reset();
  sockets_ = std::make_unique<Sockets>(config_.realtime_priority && may_use_fifo(20));
  zmq::socket_t& remote = sockets_->remote;
  remote.set(zmq::sockopt::linger, 0);
  remote.set(zmq::sockopt::rcvtimeo, config_.request_timeout_ms);
  remote.set(zmq::sockopt::sndtimeo, config_.request_timeout_ms);
  remote.connect(tcp_endpoint(config_.address));

  const std::string sub_port_text = request("SUB_PORT");
  const auto sub_port = text::parse_int(sub_port_text);
  if (!sub_port || *sub_port <= 0 || *sub_port > 65535)
    throw RunError(name_ + ": Pupil Remote answered SUB_PORT with '" + sub_port_text +
                   "', not a port");
  const std::string version = request("v");
  {
    std::lock_guard lock(mutex_);
    version_ = version;
  }
  // Time sync: the shortest round trip of "t" bounds the offset's error.
  TimeUs best_rtt = -1;
  double pupil_s = 0;
  TimeUs host_at = 0;
  for (int i = 0; i < kTimeSyncTries; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const TimeUs host0 = clock_.now_us();
    const std::string t = request("t");
    const auto rtt = std::chrono::duration_cast<std::chrono::microseconds>(
                         std::chrono::steady_clock::now() - t0)
                         .count();
    const auto value = text::parse_double(t);
    if (!value) throw RunError(name_ + ": Pupil Remote answered 't' with '" + t + "', not a time");
    if (best_rtt < 0 || rtt < best_rtt) {
      best_rtt = rtt;
      pupil_s = *value;
      host_at = (host0 + clock_.now_us()) / 2;
    }
  }
  rtt_us_ = best_rtt;

  zmq::socket_t& sub = sockets_->sub;
  sub.set(zmq::sockopt::linger, 0);
  sub.set(zmq::sockopt::rcvhwm, 100'000);  // never drop what reached us
  sub.set(zmq::sockopt::reconnect_ivl, 50);
  sub.set(zmq::sockopt::subscribe, std::string(kPupilSurfacePrefix) + config_.surface);
  static std::atomic<int> monitors{0};
  sockets_->monitor.init(sub, "inproc://persuade-pupil-monitor-" + std::to_string(monitors++),
                         ZMQ_EVENT_CONNECTED | ZMQ_EVENT_DISCONNECTED);
  sub.connect(tcp_endpoint({config_.address.host, static_cast<int>(*sub_port)}));

  const TimeUs now = clock_.now_us();
  const std::string_view v = text::trim(version);
  post(now, "tracker_info manufacturer=Pupil_Labs model=Core version=" +
                std::string(v.substr(0, v.find(' '))) +
                " rate_hz=" + fixed(config_.rate_hz, 0) + " surface=" + config_.surface +
                " screen_px=" + std::to_string(config_.width_px) + "x" +
                std::to_string(config_.height_px) +
                " confidence_threshold=" + fixed(config_.confidence_threshold, 2));
  post(now, "tracker_clock_sync pupil_time_s=" + fixed(pupil_s, 6) +
                " host_time_us=" + std::to_string(host_at) + " rtt_us=" + std::to_string(best_rtt));
  stop_requested_ = false;
  failed_ = false;
  running_ = true;
  thread_ = std::thread([this] { run(); });
  if (config_.realtime_priority) {
    sched_param param{};
    param.sched_priority = 20;
    pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &param);
  }
}

void PupilTracker::stop() {
  if (!running_) return;
  stop_requested_ = true;
  if (thread_.joinable()) thread_.join();
  sockets_.reset();
  running_ = false;
}

void PupilTracker::run() {
  zmq::socket_t& sub = sockets_->sub;
  ConnectionMonitor& monitor = sockets_->monitor;
  const std::string topic = std::string(kPupilSurfacePrefix) + config_.surface;
  const IscanFormat format = pupil_format();
  const double period_us = 1e6 / config_.rate_hz;
  const auto threshold = config_.confidence_threshold;
  std::vector<zmq::message_t> frames;
  std::vector<PupilSurfaceGaze> gazes;
  gazes.reserve(1024);
  std::vector<TrackerSample> staged;
  staged.reserve(1024);
  Stream st;
  TimeUs now = clock_.now_us();
  const TimeUs started_at = now;
  TimeUs disconnected_at = -1, last_message_host = now;
  bool any_record = false, stalled = false, connected_once = false;
  int seen_disconnects = 0, seen_connects = 0;

  const auto stage = [&](const PupilSurfaceGaze& g) {
    std::int64_t missing = 0;
    std::uint32_t flags = 0;
    if (st.have_last) {
      const bool counted = g.counter >= 0 && st.last_counter >= 0;
      if (counted ? g.counter <= st.last_counter : g.timestamp <= st.last_ts) {
        ++st.repeats;  // a gaze that does not move on: never delivered twice
        return;
      }
      const double observed_us = (g.timestamp - st.last_ts) * 1e6;
      const double expected_us = counted
                                     ? static_cast<double>(g.counter - st.last_counter) * period_us
                                     : static_cast<double>(now - st.last_host);
      if (std::fabs(observed_us - expected_us) > config_.clock_jump_ms * 1000) {
        ++st.jumps;  // keep the device timeline continuous
        st.offset_us -= std::llround(observed_us - expected_us);
      }
      if (counted) {
        missing = g.counter - st.last_counter - 1;
        if (missing > 0) {
          flags |= kSampleSequenceGap;
          add(stats_->sequence_missing, missing);
        }
      } else {
        const double step_us = std::min(observed_us, expected_us + period_us);
        if (step_us > 1.5 * period_us) {
          missing = std::max<std::int64_t>(0, std::llround(step_us / period_us) - 1);
          flags |= kSampleSuspectedDrop;
          add(stats_->suspected_drops, missing);
        }
      }
    } else {
      st.first_ts = g.timestamp;
    }
    if (st.after_reconnect) {
      flags |= kSampleAfterReconnect;
      if (disconnected_at >= 0) add(stats_->disconnected_us, now - disconnected_at);
      st.after_reconnect = false;
      disconnected_at = -1;
    }
    st.have_last = true;
    st.last_ts = g.timestamp;
    st.last_counter = g.counter;
    st.last_host = now;
    TrackerSample s;
    s.word_count = 4;
    if (g.confidence >= threshold) {
      s.words[0] = encode_iscan_word(g.x * config_.width_px, true);
      s.words[1] = encode_iscan_word((1.0 - g.y) * config_.height_px, true);
      if (s.words[0] == 0 && s.words[1] == 0) s.words[0] = 1;  // (0,0) means track loss
    } else {
      flags |= kSampleTrackLost;
      add(stats_->track_lost, 1);
    }
    s.words[2] = encode_iscan_word(std::clamp(g.confidence, 0.0, 1.0) * 100, false);
    s.gaze.index = st.next_index + missing;
    st.next_index = s.gaze.index + 1;
    s.words[3] = static_cast<std::uint16_t>(
        (g.counter >= 0 ? g.counter : s.gaze.index) % kSequenceModulus);
    TimeUs device = std::llround((g.timestamp - st.first_ts) * 1e6) + st.offset_us;
    if (device <= st.last_device) device = st.last_device + 1;
    st.last_device = device;
    s.gaze.device_time_us = device;
    s.gaze.host_time_us = now;
    s.gaze.raw_x = format.value(0, s.words[0]);
    s.gaze.raw_y = format.value(1, s.words[1]);
    s.gaze.confidence = format.confidence(std::span(s.words.data(), s.word_count));
    s.gaze.flags = flags;
    staged.push_back(s);
  };

  // One [topic, payload] message.
  const auto on_message = [&] {
    if (frames.size() != 2) {
      add(stats_->malformed_records, 1);
      post(now, "tracker_parse_loss frames=" + std::to_string(frames.size()));
      return;
    }
    if (frames[0].to_string_view() != topic) return;  // another surface sharing the prefix
    const auto& payload = frames[1];
    add(stats_->bytes_read, static_cast<std::int64_t>(payload.size()));
    gazes.clear();
    const PupilSurfaceMessage m = decode_pupil_surface_message(
        std::span(static_cast<const std::uint8_t*>(payload.data()), payload.size()), gazes);
    std::int64_t garbage = 0, cut = 0, malformed = m.bad_entries;
    switch (m.status) {
      case PupilDecodeStatus::ok:
        break;
      case PupilDecodeStatus::not_msgpack:
        garbage = 1;
        add(stats_->garbage_bytes, static_cast<std::int64_t>(payload.size()));
        break;
      case PupilDecodeStatus::truncated:
        cut = 1;
        break;
      case PupilDecodeStatus::not_a_map:
      case PupilDecodeStatus::missing_field:
        malformed += 1;
        break;
    }
    for (const PupilSurfaceGaze& g : gazes) stage(g);
    malformed += st.repeats;
    st.repeats = 0;
    add(stats_->garbage_runs, garbage);
    add(stats_->short_records, cut);
    add(stats_->malformed_records, malformed);
    if (garbage + cut + malformed > 0) {
      post(now, "tracker_parse_loss garbage_runs=" + std::to_string(garbage) +
                    " cut_short=" + std::to_string(cut) + " malformed=" +
                    std::to_string(malformed));
    }
    if (st.jumps > 0) {
      add(stats_->clock_jumps, st.jumps);
      post(now, "tracker_clock_jump count=" + std::to_string(st.jumps));
      st.jumps = 0;
    }
  };

  const auto publish = [&] {
    if (staged.empty()) return;
    any_record = true;
    for (const TrackerSample& s : staged) {
      if (!samples_.try_push(s)) add(stats_->queue_overflows, 1);
    }
    add(stats_->records, static_cast<std::int64_t>(staged.size()));
    last_device_us_.store(staged.back().gaze.device_time_us, std::memory_order_relaxed);
    staged.clear();
  };

  std::vector<zmq::pollitem_t> items = {{sub.handle(), 0, ZMQ_POLLIN, 0}};
  while (!stop_requested_.load(std::memory_order_acquire)) {
    zmq::poll(items, std::chrono::milliseconds(kPollMs));
    now = clock_.now_us();
    // Everything that reached the socket first, then connection events.
    bool got = false;
    while (zmq::recv_multipart(sub, std::back_inserter(frames), zmq::recv_flags::dontwait)) {
      got = true;
      on_message();
      frames.clear();
    }
    publish();
    if (got) {
      last_message_host = now;
      stalled = false;
    }
    while (monitor.check_event(0)) {
    }
    if (monitor.disconnected > seen_disconnects) {
      seen_disconnects = monitor.disconnected;
      if (disconnected_at < 0) disconnected_at = now;
      st.after_reconnect = true;
      post(now, "tracker_hangup " + name_);
    }
    if (monitor.connected > seen_connects) {
      seen_connects = monitor.connected;
      if (connected_once) {
        add(stats_->reconnects, 1);
        post(now, "tracker_reconnected " + name_);
      }
      connected_once = true;
    }
    const bool down = monitor.disconnected >= monitor.connected && connected_once;
    if (down && disconnected_at >= 0 &&
        now - disconnected_at > TimeUs{config_.reconnect_timeout_ms} * 1000) {
      fail(name_ + ": Pupil Capture gone; no reconnection within " +
           fixed(config_.reconnect_timeout_ms / 1000.0, 1) + " s");
      return;
    }
    if (got) continue;
    if (!any_record && now - started_at > TimeUs{config_.no_data_timeout_ms} * 1000) {
      fail(name_ + ": connected, but no gaze on surface '" + config_.surface + "' in " +
           std::to_string(config_.no_data_timeout_ms) +
           " ms (is the Surface Tracker on, the surface named so, and its markers visible?)");
      return;
    }
    if (any_record && !stalled && !down &&
        now - last_message_host > 5 * static_cast<TimeUs>(period_us) + 100'000) {
      stalled = true;
      post(now, "tracker_stall no_data_ms=" + std::to_string((now - last_message_host) / 1000));
    }
  }
}

std::size_t PupilTracker::pull(std::span<TrackerSample> out) {
  const std::size_t n = samples_.pop_into(out);
  if (n == 0 && failed_.load(std::memory_order_acquire)) {
    std::lock_guard lock(mutex_);
    throw RunError(failure_);
  }
  return n;
}

std::vector<Message> PupilTracker::pull_messages() {
  std::lock_guard lock(mutex_);
  std::vector<Message> out;
  out.swap(messages_);
  return out;
}

void PupilTracker::send_command(std::uint8_t /*byte*/) {
  // Pupil's calibration runs in Pupil Capture (docs/tracker.md); the
  // session's points are accepted on persuade's side.
  if (!running_) throw RunError(name_ + ": tracker is not connected");
}

Capabilities PupilTracker::capabilities() const {
  Capabilities c;
  c.backend = "pupil";
  c.nominal_rate_hz = config_.rate_hz;
  c.format = pupil_format();
  c.has_pupil = false;
  c.accepts_calibration_commands = false;
  c.calibration_paced_by_tracker = false;
  c.realtime = true;
  c.reconnects = true;
  return c;
}

TrackerStats PupilTracker::stats() const {
  return stats_->snapshot();
}

std::string PupilTracker::version() const {
  std::lock_guard lock(mutex_);
  return version_;
}

std::optional<std::string> probe_pupil(const HostPort& address, int timeout_ms) {
  try {
    if (!tcp_port_open(address, timeout_ms)) return std::nullopt;
    zmq::context_t context{1};
    zmq::socket_t remote{context, zmq::socket_type::req};
    remote.set(zmq::sockopt::linger, 0);
    remote.set(zmq::sockopt::rcvtimeo, timeout_ms);
    remote.set(zmq::sockopt::sndtimeo, timeout_ms);
    remote.connect(tcp_endpoint(address));
    if (!remote.send(zmq::buffer(std::string_view("v")), zmq::send_flags::none))
      return std::nullopt;
    zmq::message_t reply;
    if (!remote.recv(reply, zmq::recv_flags::none)) return std::nullopt;
    return reply.to_string();
  } catch (const zmq::error_t&) {
    return std::nullopt;
  }
}

}  // namespace persuade::tracker
