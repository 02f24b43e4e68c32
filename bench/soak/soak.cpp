// Soak: a long recording through the whole acquisition path - the ISCAN
// emulator on a pseudo-terminal (a child process, like the device) -> the
// iscan: driver (IscanTracker, its acquisition thread) -> the recording
// store (RecordingStore, its writer thread) - checking that nothing is lost
// and that memory stays flat.
//
//   build/bench/soak/soak                 one simulated hour at 60 Hz, then
//                                         ten simulated minutes at 2 kHz
//   build/bench/soak/soak --short         60 s at 60 Hz and 20 s at 2 kHz (the CI test)
//   build/bench/soak/soak --rate HZ --simulated-s S [--speedup K]
//
// Acceleration: the emulator runs on a clock K times faster than the wall
// clock, so it sends K times the nominal rate; the driver's device time is
// record index x nominal period, so what is stored is the simulated
// recording. The emulator tags every record with a sequence word, so a lost
// record is counted by the driver (sequence_missing), and the store is read
// back afterwards: stored samples must equal records sent, indices
// contiguous. Exit status 1 on any loss.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "persuade/core/clock.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/recording_store.hpp"
#include "persuade/store/store_reader.hpp"
#include "persuade/tracker/emulator.hpp"
#include "persuade/tracker/iscan_tracker.hpp"

using namespace persuade;
using namespace persuade::tracker;
using Wall = std::chrono::steady_clock;

namespace {

/// Steady time sped up `speedup` times (from the moment of construction).
class ScaledClock final : public Clock {
 public:
  explicit ScaledClock(double speedup) : speedup_(speedup), origin_us_(steady_.now_us()) {}
  TimeUs now_us() const override {
    const auto elapsed = static_cast<double>(steady_.now_us() - origin_us_);
    return origin_us_ + static_cast<TimeUs>(std::llround(elapsed * speedup_));
  }
  void sleep_until_us(TimeUs deadline) override {
    const auto wait = static_cast<double>(deadline - origin_us_) / speedup_;
    steady_.sleep_until_us(origin_us_ + static_cast<TimeUs>(std::ceil(wait)));
  }

 private:
  SteadyClock steady_;
  double speedup_;
  TimeUs origin_us_;
};

/// Resident set size of this process, MB (VmRSS or VmHWM of /proc/self/status).
double memory_mb(const char* key) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(std::strlen(key))) / 1024.0;
  }
  return -1;
}

struct SoakResult {
  std::int64_t records_sent = 0;
  std::int64_t records_received = 0;
  std::int64_t samples_stored = 0;
  std::int64_t sequence_missing = 0;
  std::int64_t index_gaps = 0;
  std::int64_t parse_losses = 0;
  std::int64_t queue_overflows = 0;
  std::int64_t store_dropped = 0;
  std::int64_t emulator_bytes_dropped = 0;
  double rss_start_mb = 0, rss_end_mb = 0, rss_peak_mb = 0;
  double wall_s = 0;
  std::int64_t loss() const {
    return (records_sent - samples_stored) + sequence_missing + index_gaps + queue_overflows +
           store_dropped;
  }
};

pid_t start_emulator(const std::string& link, double rate_hz, double simulated_s, double speedup,
                     int report_fd) {
  EmulatorConfig ec;
  ec.link = link;
  ec.rate_hz = rate_hz;
  ec.baud = 921600;
  ec.seconds = simulated_s;
  ec.word_count = 4;
  ec.sequence_word = 3;
  ec.seed = 2008;
  const pid_t child = ::fork();
  if (child == 0) {
    try {
      ScaledClock clock(speedup);
      Emulator emulator(ec, clock);
      const EmulatorSummary s = emulator.run();
      const std::int64_t figures[2] = {s.records_sent, s.bytes_dropped};
      if (::write(report_fd, figures, sizeof figures) != sizeof figures) ::_exit(3);
      ::_exit(0);
    } catch (const Error& e) {
      std::fprintf(stderr, "soak: emulator: %s\n", e.what());
      ::_exit(2);
    }
  }
  return child;
}

SoakResult soak(double rate_hz, double simulated_s, double speedup) {
  char dir_template[] = "/tmp/persuade-soak-XXXXXX";
  const std::filesystem::path dir = ::mkdtemp(dir_template);
  const std::string link = (dir / "iscan").string();
  int report[2];
  if (::pipe(report) != 0) throw RunError("soak: pipe failed");
  const auto t0 = Wall::now();
  const pid_t child = start_emulator(link, rate_hz, simulated_s, speedup, report[1]);
  ::close(report[1]);
  for (int i = 0; i < 500 && ::access(link.c_str(), F_OK) != 0; ++i) ::usleep(10'000);

  SoakResult result;
  store::StudyInfo study;
  study.name = "soak";
  study.protocol_hash = std::string(64, '0');
  study.protocol_version = "1";
  study.program_version = "soak";
  auto store = store::RecordingStore::create(dir / "soak.sqlite", study);
  store::SubjectRecord subject;
  subject.code = "SOAK";
  store->add_subject(subject);
  store::SessionRecord session;
  session.subject_code = "SOAK";
  session.tracker_uri = "iscan:" + link;
  session.sampling_rate_hz = rate_hz;
  const std::int64_t session_id = store->begin_session(session);

  SteadyClock clock;
  IscanConfig c;
  c.path = link;
  c.rate_hz = rate_hz;
  c.port.baud = 921600;
  c.format.roles = {WordRole::x, WordRole::y, WordRole::pupil, WordRole::sequence};
  IscanTracker tracker(c, clock);
  tracker.start();

  std::vector<TrackerSample> pulled(8192);
  std::vector<GazeSample> samples;
  samples.reserve(pulled.size());
  bool emulator_done = false;
  auto last_data = Wall::now();
  bool measured_start = false;
  while (true) {
    const std::size_t n = tracker.pull(pulled);
    if (n > 0) {
      samples.clear();
      for (std::size_t i = 0; i < n; ++i) samples.push_back(pulled[i].gaze);
      store->record_samples(session_id, samples);
      result.records_received += static_cast<std::int64_t>(n);
      last_data = Wall::now();
    }
    // RSS "at start": once the first simulated second is in, every thread
    // and buffer exists.
    if (!measured_start && result.records_received >= static_cast<std::int64_t>(rate_hz)) {
      result.rss_start_mb = memory_mb("VmRSS:");
      measured_start = true;
    }
    if (!emulator_done) {
      int status = 0;
      emulator_done = ::waitpid(child, &status, WNOHANG) == child;
    } else if (Wall::now() - last_data > std::chrono::milliseconds(500)) {
      break;  // the emulator has finished and the driver has nothing more
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // a presenter-like consumer
  }
  store->flush();
  result.rss_end_mb = memory_mb("VmRSS:");
  result.rss_peak_mb = memory_mb("VmHWM:");
  const TrackerStats stats = tracker.stats();
  tracker.stop();
  result.store_dropped = store->stats().dropped;
  store->close();
  result.wall_s = std::chrono::duration<double>(Wall::now() - t0).count();
  std::int64_t figures[2] = {-1, -1};
  if (::read(report[0], figures, sizeof figures) != sizeof figures)
    throw RunError("soak: the emulator did not report (it failed; see above)");
  ::close(report[0]);
  result.records_sent = figures[0];
  result.emulator_bytes_dropped = figures[1];
  result.sequence_missing = stats.sequence_missing;
  result.parse_losses = stats.parse_losses();
  result.queue_overflows = stats.queue_overflows;

  const store::StoreReader reader(dir / "soak.sqlite", store::IntegrityCheck::none);
  std::int64_t expected_index = -1;
  reader.for_each_sample(session_id, INT64_MIN, INT64_MAX, [&](const GazeSample& s) {
    if (expected_index >= 0 && s.index != expected_index) ++result.index_gaps;
    expected_index = s.index + 1;
    ++result.samples_stored;
  });
  std::filesystem::remove_all(dir);
  return result;
}

bool report(double rate_hz, double simulated_s, double speedup) {
  const SoakResult r = soak(rate_hz, simulated_s, speedup);
  std::printf(
      "soak %.0f Hz, %.0f s simulated (x%.0f): wall %.1f s; records sent %lld, received %lld, "
      "stored %lld; lost %lld (sequence gaps %lld, index gaps %lld, queue overflows %lld, store "
      "dropped %lld, parse losses %lld, emulator bytes dropped %lld); RSS start %.1f MB, end "
      "%.1f MB, peak %.1f MB\n",
      rate_hz, simulated_s, speedup, r.wall_s, static_cast<long long>(r.records_sent),
      static_cast<long long>(r.records_received), static_cast<long long>(r.samples_stored),
      static_cast<long long>(r.loss()), static_cast<long long>(r.sequence_missing),
      static_cast<long long>(r.index_gaps), static_cast<long long>(r.queue_overflows),
      static_cast<long long>(r.store_dropped), static_cast<long long>(r.parse_losses),
      static_cast<long long>(r.emulator_bytes_dropped), r.rss_start_mb, r.rss_end_mb,
      r.rss_peak_mb);
  std::fflush(stdout);
  const auto expected = static_cast<std::int64_t>(std::llround(rate_hz * simulated_s));
  return r.loss() == 0 && r.parse_losses == 0 && r.records_sent == expected &&
         r.records_received == r.records_sent;
}

}  // namespace

int main(int argc, char** argv) {
  double rate_hz = 0, simulated_s = 0, speedup = 0;
  bool short_run = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "soak: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return std::stod(argv[++i]);
    };
    if (a == "--rate")
      rate_hz = value();
    else if (a == "--simulated-s")
      simulated_s = value();
    else if (a == "--speedup")
      speedup = value();
    else if (a == "--short")
      short_run = true;
    else {
      std::fprintf(stderr, "usage: soak [--short | --rate HZ --simulated-s S [--speedup K]]\n");
      return 2;
    }
  }
  try {
    bool ok = true;
    if (rate_hz > 0) {
      ok = report(rate_hz, simulated_s, speedup > 0 ? speedup : 1);
    } else if (short_run) {
      ok = report(60, 60, 10) && ok;
      ok = report(2000, 20, 4) && ok;
    } else {
      ok = report(60, 3600, 60) && ok;
      ok = report(2000, 600, 10) && ok;
    }
    if (!ok) std::printf("soak: FAILED (records lost or not all sent)\n");
    return ok ? 0 : 1;
  } catch (const Error& e) {
    std::fprintf(stderr, "soak: %s\n", e.what());
    return 1;
  }
}
