#include "persuade/tracker/emulator.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <random>

#include "persuade/core/error.hpp"
#include "persuade/core/text.hpp"
#include "persuade/tracker/port.hpp"
#include "persuade/tracker/sim.hpp"

namespace persuade::tracker {
namespace fs = std::filesystem;

namespace {

constexpr std::int64_t kSequenceModulus = 16384;

TimeUs parse_duration_us(std::string_view s, std::string_view item) {
  double scale = 0;
  std::string_view number = s;
  if (s.size() > 2 && s.substr(s.size() - 2) == "ms") {
    scale = 1000;
    number = s.substr(0, s.size() - 2);
  } else if (s.size() > 1 && s.back() == 's') {
    scale = 1e6;
    number = s.substr(0, s.size() - 1);
  }
  const auto v = text::parse_double(number);
  if (scale == 0 || !v || *v < 0 || !std::isfinite(*v)) {
    throw InputError("--faults: '" + std::string(item) +
                     "': expected a duration like 200ms or 5s, got '" + std::string(s) + "'");
  }
  return static_cast<TimeUs>(std::llround(*v * scale));
}

}  // namespace

FaultPlan FaultPlan::parse(std::string_view spec) {
  FaultPlan plan;
  for (auto raw : text::split(spec, ',')) {
    const auto item = text::trim(raw);
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const auto at = item.find('@');
    const std::string_view name = item.substr(0, std::min(eq, at));
    if (name == "garbage" || name == "truncate") {
      const auto v =
          eq == std::string_view::npos ? std::nullopt : text::parse_double(item.substr(eq + 1));
      if (!v || *v < 0 || *v > 1) {
        throw InputError("--faults: '" + std::string(item) +
                         "': expected a probability per record in 0..1, e.g. " + std::string(name) +
                         "=0.01");
      }
      (name == "garbage" ? plan.garbage_probability : plan.truncate_probability) = *v;
    } else if (name == "stall" || name == "hangup" || name == "jump") {
      if (at == std::string_view::npos) {
        throw InputError("--faults: '" + std::string(item) + "': expected " + std::string(name) +
                         (name == "stall"  ? "=DURATION@TIME, e.g. stall=200ms@5s"
                          : name == "jump" ? "=DURATION@TIME, e.g. jump=2s@3s"
                                           : "[=DURATION]@TIME, e.g. hangup@20s"));
      }
      TimedFault f;
      f.at_us = parse_duration_us(item.substr(at + 1), item);
      if (eq != std::string_view::npos && eq < at) {
        f.duration_us = parse_duration_us(item.substr(eq + 1, at - eq - 1), item);
      } else if (name != "hangup") {
        throw InputError("--faults: '" + std::string(item) + "': a " + std::string(name) +
                         " needs a duration, e.g. " + std::string(name) + "=200ms@5s");
      } else {
        f.duration_us = 500'000;
      }
      (name == "stall" ? plan.stalls : name == "jump" ? plan.jumps : plan.hangups).push_back(f);
    } else {
      const std::string hint =
          text::nearest(name, {"garbage", "truncate", "stall", "hangup", "jump"});
      throw InputError("--faults: unknown fault '" + std::string(name) + "'" +
                       (hint.empty() ? " (expected garbage, truncate, stall, hangup or jump)"
                                     : " (did you mean " + hint + "?)"));
    }
  }
  return plan;
}

struct Emulator::Impl {
  EmulatorConfig config;
  Clock& clock;
  int master = -1;
  std::string slave_path;
  std::shared_ptr<GazeSource> gaze;
  VirtualEye eye;
  std::mt19937_64 rng;
  mutable std::mutex mutex;
  EmulatorSummary summary;
  std::vector<std::uint8_t> out;

  Impl(EmulatorConfig c, Clock& clk)
      : config(std::move(c)),
        clock(clk),
        gaze(config.gaze
                 ? config.gaze
                 : std::make_shared<WanderingGaze>(config.width_px, config.height_px, config.seed)),
        eye(config.width_px, config.height_px, EyeDistortion{}, config.noise_px, 0.0,
            config.seed + 1),
        rng(config.seed) {}

  void open_pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master < 0)
      throw RunError(std::string("cannot create a pseudo-terminal (") + std::strerror(errno) + ")");
    char name[128];
    if (::grantpt(master) != 0 || ::unlockpt(master) != 0 ||
        ::ptsname_r(master, name, sizeof name) != 0) {
      const int e = errno;
      ::close(master);
      master = -1;
      throw RunError(std::string("cannot set up the pseudo-terminal (") + std::strerror(e) + ")");
    }
    ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
    // Raw mode from the start, so nothing the driver sends is echoed back
    // before it configures the port itself.
    const int slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave >= 0) {
      termios tio{};
      if (::tcgetattr(slave, &tio) == 0) {
        ::cfmakeraw(&tio);
        ::tcsetattr(slave, TCSANOW, &tio);
      }
      ::close(slave);
    }
    slave_path = name;
    std::error_code ec;
    if (fs::is_symlink(config.link, ec)) fs::remove(config.link, ec);
    fs::create_symlink(slave_path, config.link, ec);
    if (ec) {
      throw RunError(config.link.string() + ": cannot create the symlink (" + ec.message() + ")");
    }
    std::lock_guard lock(mutex);
    summary.pty_path = slave_path;
  }

  // The link goes with the pty, as a device node goes with an unplugged
  // adapter: left in place, it names a /dev/pts number the kernel may give to
  // another process's pty during a hang-up, and a driver reopening it would
  // read that stream (seen with two pty tests in parallel: two reconnects,
  // more samples than records sent).
  void close_pty() {
    if (master >= 0) ::close(master);
    master = -1;
    std::error_code ec;
    if (fs::is_symlink(config.link, ec)) fs::remove(config.link, ec);
  }

  /// Reads command bytes; returns false when the slave side is closed.
  bool service_commands(bool& streaming, TimeUs device_now) {
    if (master < 0) return false;
    std::uint8_t buf[64];
    for (;;) {
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n <= 0) return !(n < 0 && errno == EIO);
      for (ssize_t i = 0; i < n; ++i) {
        const std::uint8_t b = buf[i];
        if (b == config.commands.start) {
          streaming = true;
          std::lock_guard lock(mutex);
          summary.started = true;
        } else if (b == config.commands.stop) {
          streaming = false;
        } else {
          eye.command(b, gaze->gaze_at(device_now));
        }
      }
    }
  }

  void write_bytes(std::int64_t& dropped) {
    std::size_t done = 0;
    while (done < out.size()) {
      const ssize_t n = ::write(master, out.data() + done, out.size() - done);
      if (n > 0) {
        done += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && errno == EAGAIN) {
        pollfd p{master, POLLOUT, 0};
        if (::poll(&p, 1, 100) > 0 && (p.revents & POLLOUT) != 0) continue;
      }
      dropped += static_cast<std::int64_t>(out.size() - done);
      return;
    }
  }
};

Emulator::Emulator(EmulatorConfig config, Clock& clock) {
  if (!(config.rate_hz > 0 && config.rate_hz <= 10000)) {
    throw InputError("--rate: expected 0 < rate <= 10000 Hz");
  }
  check_baud(config.baud);
  if (config.sequence_word >= static_cast<int>(kIscanMaxWords)) {
    throw InputError("--sequence-word: a record has words 0..5");
  }
  if (config.sequence_word >= config.word_count) config.word_count = config.sequence_word + 1;
  if (config.word_count < 1 || config.word_count > static_cast<int>(kIscanMaxWords)) {
    throw InputError("--words: an ISCAN record has 1 to 6 words");
  }
  const auto dir = config.link.parent_path();
  if (!dir.empty() && !fs::is_directory(dir)) {
    throw InputError("--link: directory " + dir.string() + " does not exist");
  }
  std::error_code ec;
  if (fs::exists(fs::symlink_status(config.link, ec)) && !fs::is_symlink(config.link, ec)) {
    throw InputError("--link: " + config.link.string() + " exists and is not a symlink");
  }
  impl_ = std::make_unique<Impl>(std::move(config), clock);
  impl_->open_pty();
}

Emulator::~Emulator() {
  impl_->close_pty();
  std::error_code ec;
  if (fs::is_symlink(impl_->config.link, ec)) fs::remove(impl_->config.link, ec);
}

std::string Emulator::pty_path() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->summary.pty_path;
}

EmulatorSummary Emulator::summary() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->summary;
}

EmulatorSummary Emulator::run() {
  Impl& m = *impl_;
  const EmulatorConfig& c = m.config;
  const double period = 1e6 / c.rate_hz;
  const std::int64_t total =
      c.seconds > 0 ? static_cast<std::int64_t>(std::llround(c.seconds * c.rate_hz)) : -1;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uniform_int_distribution<int> garbage_length(1, 16);
  std::uniform_int_distribution<int> garbage_byte(0, 254);
  std::uniform_int_distribution<int> truncate_words(0, c.word_count - 1);

  bool streaming = !c.wait_for_start;
  std::int64_t index = 0;
  TimeUs anchor = -1;  // clock time of record 0 (re-anchored after a pause)
  bool previous_truncated = false;
  std::size_t hangup_next = 0;
  TimeUs reopen_at = -1;
  bool replugged = false;
  std::int64_t dropped = 0;
  EmulatorSummary local;

  while (!stop_.load(std::memory_order_acquire) && (total < 0 || index < total)) {
    const TimeUs now = m.clock.now_us();
    const TimeUs stream_time =
        static_cast<TimeUs>(std::llround(static_cast<double>(index) * period));
    if (m.master < 0) {
      // Hung up: wait out the hang-up, then plug a new pty in.
      if (now < reopen_at) {
        m.clock.sleep_until_us(std::min(reopen_at, now + 20'000));
        continue;
      }
      m.open_pty();
      streaming = false;  // the driver sends the start byte again after reconnecting
      replugged = true;
      continue;
    }
    // While streaming, commands are read only after waking for a record
    // (below); reading them here too would let a byte the driver writes
    // while this thread loops act on this record or on the next one,
    // depending on scheduling, which breaks lock step's determinism (the
    // eye's accept-point captures gaze at the record's time).
    const bool paused = !streaming || !local.started;
    const bool slave_open = !paused || m.service_commands(streaming, stream_time);
    if (!streaming || (!slave_open && !local.started)) {
      if (replugged && anchor >= 0) {
        // The tracker keeps producing records while the adapter is
        // re-enumerated and the driver reconnects; nobody receives them.
        const auto due = static_cast<std::int64_t>(static_cast<double>(now - anchor) / period);
        if (due > index) {
          local.records_during_hangup += due - index;
          local.records_generated += due - index;
          index = due;
        }
      } else {
        anchor = -1;  // paused by the stop byte: resume where it left off
      }
      m.clock.sleep_until_us(now + 1'000);
      continue;
    }
    replugged = false;
    if (!local.started) local.started = true;
    if (anchor < 0) anchor = now - stream_time;
    const TimeUs deadline = anchor + stream_time;
    m.clock.sleep_until_us(deadline);
    // Every command written before time reached this record's deadline acts
    // before the record (under lock step the leader writes its commands
    // before it moves time on, and waits for the record after).
    m.service_commands(streaming, stream_time);
    if (!streaming) continue;  // a stop byte: this record is not sent

    // Hang-up due?
    if (hangup_next < c.faults.hangups.size() &&
        stream_time >= c.faults.hangups[hangup_next].at_us) {
      const TimedFault& h = c.faults.hangups[hangup_next++];
      m.close_pty();
      ++local.hangups;
      reopen_at = m.clock.now_us() + h.duration_us;
      // Record slots during the hang-up are skipped: the counter moves on.
      const auto skipped =
          static_cast<std::int64_t>(std::llround(static_cast<double>(h.duration_us) / period));
      local.records_during_hangup += skipped;
      local.records_generated += skipped;
      index += skipped;
      previous_truncated = false;
      continue;
    }
    bool stalled = false;
    for (const auto& s : c.faults.stalls) {
      if (stream_time >= s.at_us && stream_time < s.at_us + s.duration_us) stalled = true;
    }
    ++local.records_generated;
    if (stalled) {
      ++local.records_stalled;
      ++index;
      previous_truncated = false;
      continue;
    }
    m.out.clear();
    if (!previous_truncated && c.faults.garbage_probability > 0 &&
        uniform(m.rng) < c.faults.garbage_probability) {
      const int n = garbage_length(m.rng);
      for (int i = 0; i < n; ++i) {
        int b = garbage_byte(m.rng);
        if (b >= kIscanHeaderByte) ++b;  // never the header byte
        m.out.push_back(static_cast<std::uint8_t>(b));
      }
      local.garbage_bytes += n;
      ++local.garbage_runs;
    }
    std::uint16_t words[kIscanMaxWords] = {};
    const ScreenPoint gaze = m.gaze->gaze_at(stream_time);
    const auto reading = m.eye.sample(gaze);
    if (reading) {
      words[0] = encode_iscan_word(reading->x, false);
      if (c.word_count > 1) words[1] = encode_iscan_word(reading->y, false);
    }
    if (c.word_count > 2) words[2] = encode_iscan_word(40.0, false);
    if (c.sequence_word >= 0)
      words[c.sequence_word] = static_cast<std::uint16_t>(index % kSequenceModulus);
    std::size_t send_words = static_cast<std::size_t>(c.word_count);
    // Never the last record: a short record is only recognisable by the
    // header that follows it.
    const bool truncate = c.faults.truncate_probability > 0 &&
                          uniform(m.rng) < c.faults.truncate_probability &&
                          (total < 0 || index + 1 < total);
    if (truncate) send_words = static_cast<std::size_t>(truncate_words(m.rng));
    append_iscan_record(std::span<const std::uint16_t>(words, send_words), m.out);
    m.write_bytes(dropped);
    if (truncate) {
      ++local.records_truncated;
    } else {
      ++local.records_sent;
    }
    previous_truncated = truncate;
    ++index;
    if ((index & 63) == 0) {
      std::lock_guard lock(m.mutex);
      const std::string path = m.summary.pty_path;
      m.summary = local;
      m.summary.pty_path = path;
      m.summary.bytes_dropped = dropped;
    }
  }
  // Closing the master discards what the reader has not read yet: keep the
  // pty open a moment so the last records reach the driver.
  if (m.master >= 0) m.clock.sleep_until_us(m.clock.now_us() + 200'000);
  std::lock_guard lock(m.mutex);
  const std::string path = m.summary.pty_path;
  m.summary = local;
  m.summary.pty_path = path;
  m.summary.bytes_dropped = dropped;
  return m.summary;
}

}  // namespace persuade::tracker
