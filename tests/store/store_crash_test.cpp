// SIGKILL during recording: a child process records samples through the
// writer thread, flushes every 200 samples, and reports each hand-over and
// each completed flush through a pipe; the parent kills it 150 samples
// after the k-th flush report (a known event, not a timer) and checks what
// survived:
// a gap-free prefix holding at least everything flushed before the kill.
// How old the oldest lost sample was is printed (a figure, not asserted:
// the commit interval's bound is measured by bench/store).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "persuade/store/recording_store.hpp"
#include "persuade/store/store_reader.hpp"
#include "store_fixture.hpp"
#include "test_support.hpp"

namespace persuade::store {
namespace {
using persuade::testing::TempDir;
using namespace persuade::store::testing;

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct Progress {
  std::int64_t index;
  std::int64_t handed_over_ns;  // after record_sample() returned
  bool flushed;                 // flush() returned: every index <= this one is committed
};

constexpr std::int64_t kFlushEvery = 200;

// The child: open the store, record at ~2 kHz until killed.
[[noreturn]] void record_until_killed(const std::filesystem::path& path, std::int64_t session,
                                      int report_fd) {
  try {
    auto store = RecordingStore::open(path);
    for (std::int64_t i = 0;; ++i) {
      store->record_sample(session, make_sample(i));
      const bool flush = (i + 1) % kFlushEvery == 0;
      if (flush) store->flush();
      const Progress p{i, monotonic_ns(), flush};
      if (::write(report_fd, &p, sizeof p) != static_cast<ssize_t>(sizeof p)) ::_exit(3);
      if (i % 4 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  } catch (...) {
    ::_exit(2);
  }
}

struct KillOutcome {
  std::vector<Progress> reported;
  std::int64_t kill_ns = 0;
  std::int64_t flushed_before_kill = 0;  ///< samples committed for certain at the kill
};

KillOutcome run_and_kill(const std::filesystem::path& path, std::int64_t session,
                         int kill_after_flushes) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(fds[0]);
    record_until_killed(path, session, fds[1]);
  }
  ::close(fds[1]);
  KillOutcome outcome;
  Progress p{};
  int flushes = 0;
  // Killed 150 hand-overs after the k-th flush: samples are in flight then
  // (queued, some perhaps committed by the writer's own interval).
  std::int64_t kill_at = -1;
  while (static_cast<std::int64_t>(outcome.reported.size()) != kill_at &&
         ::read(fds[0], &p, sizeof p) == static_cast<ssize_t>(sizeof p)) {
    outcome.reported.push_back(p);
    if (p.flushed && ++flushes == kill_after_flushes) {
      outcome.flushed_before_kill = p.index + 1;
      kill_at = p.index + 1 + 150;
    }
  }
  outcome.kill_ns = monotonic_ns();
  ::kill(child, SIGKILL);
  while (::read(fds[0], &p, sizeof p) == static_cast<ssize_t>(sizeof p))
    outcome.reported.push_back(p);
  ::close(fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "child ended early: " << status;
  return outcome;
}

TEST(StoreCrash, SigkillMidRecordingLosesNothingCommitted) {
  for (const int kill_after_flushes : {1, 2, 4, 7}) {
    TempDir dir;
    const auto path = dir / "crash.persuade";
    std::int64_t session = 0;
    {
      auto store = RecordingStore::create(path, make_study());
      store->add_subject(make_subject("S01", 0));
      SessionRecord s;
      s.subject_code = "S01";
      session = store->begin_session(s);
      store->close();
    }
    SCOPED_TRACE("kill after flush " + std::to_string(kill_after_flushes));
    const KillOutcome outcome = run_and_kill(path, session, kill_after_flushes);
    ASSERT_EQ(outcome.flushed_before_kill, kill_after_flushes * kFlushEvery);

    // The store opens (full integrity check) and holds a gap-free prefix.
    const StoreReader reader(path, IntegrityCheck::full);
    EXPECT_EQ(reader.integrity_check(), "ok");
    const auto stored = reader.raw_samples(session);
    for (std::size_t i = 0; i < stored.size(); ++i)
      ASSERT_EQ(stored[i].index, static_cast<std::int64_t>(i));

    EXPECT_GE(static_cast<std::int64_t>(stored.size()), outcome.flushed_before_kill)
        << "samples committed before the kill are missing";
    EXPECT_LE(static_cast<std::int64_t>(stored.size()),
              static_cast<std::int64_t>(outcome.reported.size()) + 1);
    // The figure: how long before the kill the oldest lost sample was handed over.
    double oldest_lost_ms = 0;
    if (stored.size() < outcome.reported.size()) {
      oldest_lost_ms =
          static_cast<double>(outcome.kill_ns - outcome.reported[stored.size()].handed_over_ns) /
          1e6;
    }
    std::printf("kill after flush %d: %zu handed over, %zu stored, %lld committed for certain; "
                "oldest lost sample handed over %.1f ms before the kill\n",
                kill_after_flushes, outcome.reported.size(), stored.size(),
                static_cast<long long>(outcome.flushed_before_kill), oldest_lost_ms);
    // The samples are intact, not just present.
    if (!stored.empty()) {
      EXPECT_EQ(stored.back().host_time_us, make_sample(stored.back().index).host_time_us);
    }
  }
}

}  // namespace
}  // namespace persuade::store
