// SIGKILL during recording: a child process records samples through the
// writer thread and reports each hand-over through a pipe with a timestamp;
// the parent kills it at a random moment and checks what survived.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <thread>
#include <vector>

#include "persuade/core/store/recording_store.hpp"
#include "persuade/core/store/store_reader.hpp"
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
};

// The child: open the store, record at ~2 kHz until killed.
[[noreturn]] void record_until_killed(const std::filesystem::path& path, std::int64_t session,
                                      int report_fd) {
  try {
    auto store = RecordingStore::open(path);
    for (std::int64_t i = 0;; ++i) {
      store->record_sample(session, make_sample(i));
      const Progress p{i, monotonic_ns()};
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
};

KillOutcome run_and_kill(const std::filesystem::path& path, std::int64_t session,
                         std::chrono::milliseconds delay) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(fds[0]);
    record_until_killed(path, session, fds[1]);
  }
  ::close(fds[1]);
  KillOutcome outcome;
  const auto deadline = std::chrono::steady_clock::now() + delay;
  Progress p{};
  // Drain the pipe while waiting so the child never blocks on it.
  while (std::chrono::steady_clock::now() < deadline) {
    if (::read(fds[0], &p, sizeof p) == static_cast<ssize_t>(sizeof p))
      outcome.reported.push_back(p);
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

TEST(StoreCrash, SigkillMidRecordingLosesNothingOlderThan100ms) {
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> delay_ms(250, 900);
  for (int round = 0; round < 4; ++round) {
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
    const auto delay = std::chrono::milliseconds(delay_ms(rng));
    SCOPED_TRACE("round " + std::to_string(round) + ", kill after " +
                 std::to_string(delay.count()) + " ms");
    const KillOutcome outcome = run_and_kill(path, session, delay);
    ASSERT_GT(outcome.reported.size(), 50u);

    // The store opens (full integrity check) and holds a gap-free prefix.
    const StoreReader reader(path, IntegrityCheck::full);
    EXPECT_EQ(reader.integrity_check(), "ok");
    const auto stored = reader.raw_samples(session);
    for (std::size_t i = 0; i < stored.size(); ++i)
      ASSERT_EQ(stored[i].index, static_cast<std::int64_t>(i));

    const std::int64_t cutoff_ns = outcome.kill_ns - 100'000'000;
    std::int64_t must_have = 0;
    for (const Progress& p : outcome.reported) {
      if (p.handed_over_ns < cutoff_ns) must_have = p.index + 1;
    }
    EXPECT_GE(static_cast<std::int64_t>(stored.size()), must_have)
        << "samples handed over more than 100 ms before the kill are missing";
    EXPECT_LE(static_cast<std::int64_t>(stored.size()),
              static_cast<std::int64_t>(outcome.reported.size()) + 1);
    std::printf("kill after %lld ms: %zu handed over, %zu stored, %lld required\n",
                static_cast<long long>(delay.count()), outcome.reported.size(), stored.size(),
                static_cast<long long>(must_have));
    // The samples are intact, not just present.
    if (!stored.empty()) {
      EXPECT_EQ(stored.back().host_time_us, make_sample(stored.back().index).host_time_us);
    }
  }
}

}  // namespace
}  // namespace persuade::store
