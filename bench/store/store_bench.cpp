// Recording-store benchmark driver. Prints:
//  1. write throughput (samples/s) to disk, synchronous=FULL vs NORMAL;
//  2. producer cost per record_sample() call against a bare mutex+vector
//     push (the floor for any queue of this kind), measured in the same run;
//  3. file size per hour at 60 Hz (and 2 kHz, extrapolated from 10 min);
//  4. commit cadence and longest commit while recording in real time at 60 Hz.
// Usage: store_bench [--quick]   (--quick: smaller counts, for CI smoke runs)
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "persuade/store/recording_store.hpp"

namespace {
namespace fs = std::filesystem;
using namespace persuade;
using namespace persuade::store;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

GazeSample sample(std::int64_t i, double rate_hz) {
  GazeSample s;
  s.index = i;
  s.device_time_us = static_cast<TimeUs>(std::llround(static_cast<double>(i) * 1e6 / rate_hz));
  s.host_time_us = s.device_time_us + 3000 + (i % 5) * 37;
  const double t = static_cast<double>(i) / rate_hz;
  s.raw_x = 2100.0 + 310.0 * std::sin(0.7 * t) + 0.1 * static_cast<double>(i % 13);
  s.raw_y = 1800.0 + 250.0 * std::cos(0.9 * t) - 0.1 * static_cast<double>(i % 11);
  s.x_px = 640.0 + 400.0 * std::sin(0.7 * t);
  s.y_px = 512.0 + 300.0 * std::cos(0.9 * t);
  s.pupil = 1150.0 + static_cast<double>(i % 97);
  s.flags = kSampleValid;
  return s;
}

struct TempStore {
  fs::path dir;
  fs::path path;
  TempStore() {
    dir = fs::temp_directory_path() / ("persuade-store-bench-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    path = dir / "bench.persuade";
    fs::remove(path);
  }
  ~TempStore() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

std::unique_ptr<RecordingStore> new_store(const fs::path& path, std::int64_t& session,
                                          Durability durability, double rate_hz) {
  fs::remove(path);
  StudyInfo study;
  study.name = "bench";
  study.protocol_hash = std::string(64, 'a');
  study.protocol_version = "1";
  StoreOptions options;
  options.durability = durability;
  auto store = RecordingStore::create(path, study, options);
  SubjectRecord subject;
  subject.code = "B01";
  store->add_subject(subject);
  SessionRecord s;
  s.subject_code = "B01";
  s.sampling_rate_hz = rate_hz;
  session = store->begin_session(s);
  return store;
}

double throughput(const fs::path& path, Durability durability, std::int64_t n) {
  std::int64_t session = 0;
  auto store = new_store(path, session, durability, 2000);
  std::vector<GazeSample> batch;
  const auto t0 = Clock::now();
  for (std::int64_t i = 0; i < n; i += 1000) {
    batch.clear();
    for (std::int64_t k = i; k < i + 1000 && k < n; ++k) batch.push_back(sample(k, 2000));
    store->record_samples(session, batch);
  }
  store->flush();
  const double s = seconds_since(t0);
  store->close();
  return static_cast<double>(n) / s;
}

void producer_cost(const fs::path& path, std::int64_t n) {
  std::int64_t session = 0;
  auto store = new_store(path, session, Durability::full, 2000);
  std::vector<GazeSample> samples;
  samples.reserve(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) samples.push_back(sample(i, 2000));
  // Pace the producer in bursts (as a tracker delivers) so the queue stays
  // small and the measurement is the call, not memory growth.
  double store_ns = 0, baseline_ns = 0;
  std::mutex mutex;
  std::vector<std::pair<std::int64_t, GazeSample>> sink;
  sink.reserve(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; i += 2000) {
    const std::int64_t end = std::min(n, i + 2000);
    auto t0 = Clock::now();
    for (std::int64_t k = i; k < end; ++k)
      store->record_sample(session, samples[static_cast<std::size_t>(k)]);
    store_ns += seconds_since(t0) * 1e9;
    t0 = Clock::now();
    for (std::int64_t k = i; k < end; ++k) {
      std::lock_guard lock(mutex);
      sink.emplace_back(session, samples[static_cast<std::size_t>(k)]);
    }
    baseline_ns += seconds_since(t0) * 1e9;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  store->close();
  std::printf(
      "producer cost per record_sample(): %.1f ns; bare mutex+vector push: %.1f ns "
      "(ratio %.2f)\n",
      store_ns / static_cast<double>(n), baseline_ns / static_cast<double>(n),
      store_ns / baseline_ns);
}

double megabytes_for(const fs::path& path, double rate_hz, std::int64_t n) {
  std::int64_t session = 0;
  auto store = new_store(path, session, Durability::normal, rate_hz);
  std::vector<GazeSample> batch;
  for (std::int64_t i = 0; i < n; i += 1000) {
    batch.clear();
    for (std::int64_t k = i; k < i + 1000 && k < n; ++k) batch.push_back(sample(k, rate_hz));
    store->record_samples(session, batch);
    // One message per second of recording, as the presenter logs events.
    const std::int64_t seconds = static_cast<std::int64_t>(static_cast<double>(i) / rate_hz);
    if (static_cast<std::int64_t>(static_cast<double>(i + 1000) / rate_hz) > seconds) {
      store->record_message(session, Message{batch.front().device_time_us, 0, "frame_flip 1234"});
    }
  }
  store->close();
  return static_cast<double>(fs::file_size(path)) / 1e6;
}

void realtime_60hz(const fs::path& path, double seconds) {
  std::int64_t session = 0;
  auto store = new_store(path, session, Durability::full, 60);
  const auto t0 = Clock::now();
  const auto n = static_cast<std::int64_t>(seconds * 60);
  for (std::int64_t i = 0; i < n; ++i) {
    std::this_thread::sleep_until(t0 + std::chrono::microseconds(i * 16667));
    store->record_sample(session, sample(i, 60));
  }
  store->flush();
  const WriterStats stats = store->stats();
  store->close();
  std::printf(
      "real time 60 Hz for %.0f s: %lld transactions (%.1f per s), largest batch %lld rows, "
      "longest commit %.2f ms (synchronous=FULL)\n",
      seconds, static_cast<long long>(stats.transactions),
      static_cast<double>(stats.transactions) / seconds, static_cast<long long>(stats.max_batch),
      stats.max_commit_ms);
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  TempStore temp;
  const std::int64_t n = quick ? 100'000 : 1'000'000;
  const double full = throughput(temp.path, Durability::full, n);
  const double normal = throughput(temp.path, Durability::normal, n);
  std::printf(
      "write throughput (%lld samples): synchronous=FULL %.0f samples/s, NORMAL %.0f "
      "samples/s (FULL/NORMAL %.2f); 2 kHz needs 2000\n",
      static_cast<long long>(n), full, normal, full / normal);
  producer_cost(temp.path, quick ? 20'000 : 200'000);
  const std::int64_t hour_60 = quick ? 21'600 : 216'000;
  const double mb60 =
      megabytes_for(temp.path, 60, hour_60) * (216'000.0 / static_cast<double>(hour_60));
  const std::int64_t ten_min_2k = quick ? 120'000 : 1'200'000;
  const double mb2k =
      megabytes_for(temp.path, 2000, ten_min_2k) * (7'200'000.0 / static_cast<double>(ten_min_2k));
  std::printf("file size per hour: 60 Hz %.1f MB (%.1f bytes/sample), 2 kHz %.0f MB%s\n", mb60,
              mb60 * 1e6 / 216'000.0, mb2k,
              quick ? " (extrapolated from 6 min / 1 min)" : " (2 kHz extrapolated from 10 min)");
  realtime_60hz(temp.path, quick ? 1.0 : 5.0);
  return 0;
}
