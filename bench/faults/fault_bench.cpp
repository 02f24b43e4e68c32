// Fault injection across many seeds, from outside the process, with the
// real `persuade` executable:
//
//   kill    SIGKILL of `persuade run --virtual-subject --fast` at a random
//           moment of the session, then `persuade run --resume`;
//   disk    a full disk while recording (the store's fault-injection VFS,
//           PERSUADE_STORE_FAULT_WRITE_LIMIT = a random byte budget), then
//           `--resume` with the disk "freed";
//   corrupt a finished store truncated or overwritten with random bytes at
//           random places, then `persuade store info --check full` and
//           `persuade export csv` on it.
//
// After every fault it checks: the process ended with a status and, when it
// failed, one line "persuade: <file>: ..." on stderr (never a signal or an
// "internal error"); for kill/disk, the store opens and passes
// integrity_check, its samples are a gap-free prefix, every sample seen
// committed before the fault is still there, and the resumed session ends
// with all 13 trials complete; for corrupt, the file is left untouched and
// no output is left behind.
//
//   build/bench/faults/fault_bench [--seeds N] [--first-seed S] [kill|disk|corrupt ...]
//
// Needs no X display: the virtual subject's sessions present headless.
// Prints one line per run and a summary; exit status 1 if any run broke a
// rule.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "persuade/core/error.hpp"
#include "persuade/store/store_reader.hpp"
#include "persuade/core/text.hpp"
#include "persuade/filter/mesh_io.hpp"
#include "persuade/filter/procedural.hpp"
#include "persuade/protocols/protocol.hpp"
#include "persuade/protocols/stimuli.hpp"
#include "persuade/stimulus/image.hpp"
#include "small_study.hpp"

extern char** environ;

using namespace persuade;
namespace fs = std::filesystem;
using Wall = std::chrono::steady_clock;

namespace {

constexpr std::size_t kTrials = 13;

void write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

/// A child `persuade` process with stdout/stderr in files.
struct Child {
  pid_t pid = -1;
  fs::path out, err;
};

Child spawn_persuade(const std::vector<std::string>& args, const fs::path& log_stem,
                     const std::map<std::string, std::string>& extra_env = {}) {
  Child child;
  child.out = log_stem.string() + ".out";
  child.err = log_stem.string() + ".err";
  std::vector<std::string> argv_text{PERSUADE_EXE};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e) env_text.emplace_back(*e);
  for (const auto& [k, v] : extra_env) env_text.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, child.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_addopen(&actions, 2, child.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  if (posix_spawn(&child.pid, argv[0], &actions, nullptr, argv.data(), envp.data()) != 0)
    throw RunError("cannot start " + argv_text[0]);
  posix_spawn_file_actions_destroy(&actions);
  return child;
}

/// Exit status, or 128 + signal.
int wait_for(const Child& child) {
  int status = 0;
  ::waitpid(child.pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

struct Outcome {
  std::string problem;  ///< empty: every rule held
  void require(bool ok, const std::string& what) {
    if (!ok && problem.empty()) problem = what;
  }
};

/// A failed command must say why in one line naming `file`.
void require_one_line_error(Outcome& o, int status, const std::string& err,
                            const std::string& file) {
  o.require(status < 128, "ended by signal " + std::to_string(status - 128));
  if (status == 0 || status >= 128) return;
  std::vector<std::string> lines;
  for (const auto& line : text::split(err, '\n'))
    if (!line.empty()) lines.emplace_back(line);
  o.require(!lines.empty(), "exit " + std::to_string(status) + " without a message");
  if (lines.empty()) return;
  const std::string& last = lines.back();
  o.require(last.rfind("persuade: " + file, 0) == 0, "message does not name the file: " + last);
  o.require(last.find("internal error") == std::string::npos, "internal error: " + last);
}

/// What a poller saw committed in the store while the run was going.
struct Seen {
  std::int64_t samples = 0;
  std::int64_t newest_index = -1;
};

std::optional<Seen> look(const fs::path& store, const std::string& subject) {
  try {
    const store::StoreReader reader(store, store::IntegrityCheck::none);
    const auto sessions = reader.sessions(subject);
    if (sessions.empty()) return std::nullopt;
    Seen seen;
    const auto raw = reader.raw_samples(sessions.back().id);
    seen.samples = static_cast<std::int64_t>(raw.size());
    seen.newest_index = raw.empty() ? -1 : raw.back().index;
    return seen;
  } catch (const Error&) {
    return std::nullopt;  // not created yet, or mid-creation
  }
}

/// The rules every store must satisfy after a fault and a resumed run.
void check_store_after(Outcome& o, const fs::path& store, const std::string& subject,
                       const std::optional<Seen>& seen_before_fault, bool expect_complete) {
  try {
    const store::StoreReader reader(store, store::IntegrityCheck::full);
    o.require(reader.integrity_check() == "ok", "integrity_check failed");
    const auto sessions = reader.sessions(subject);
    o.require(!sessions.empty(), "no session recorded");
    if (sessions.empty()) return;
    for (const auto& session : sessions) {
      const auto raw = reader.raw_samples(session.id);
      if (raw.empty()) continue;
      o.require(raw.front().index == 0, "session does not start at sample 0");
      o.require(raw.back().index - raw.front().index + 1 == static_cast<std::int64_t>(raw.size()),
                "hole in the committed samples");
    }
    if (seen_before_fault && seen_before_fault->samples > 0) {
      // The interrupted session is the first one (a resume starts another).
      const auto raw = reader.raw_samples(sessions.front().id);
      o.require(static_cast<std::int64_t>(raw.size()) >= seen_before_fault->samples,
                "samples committed before the fault were lost (" +
                    std::to_string(seen_before_fault->samples) + " seen, " +
                    std::to_string(raw.size()) + " after)");
      o.require(!raw.empty() && raw.back().index >= seen_before_fault->newest_index,
                "the newest committed sample was lost");
    }
    if (expect_complete) {
      std::size_t complete = 0;  // the store holds every seed's subject
      for (const auto& trial : reader.complete_trials(true))
        if (trial.subject_code == subject) ++complete;
      o.require(complete == kTrials, "resumed session has " + std::to_string(complete) +
                                         " complete trials, expected 13");
    }
  } catch (const Error& e) {
    o.require(false, std::string("store does not open: ") + e.what());
  }
}

class Bench {
 public:
  explicit Bench(fs::path dir) : dir_(std::move(dir)) {
    persuade::testing::write_small_study(dir_, "fault-bench");
  }

  fs::path protocol() const { return dir_ / "study.toml"; }
  fs::path store() const { return dir_ / "study.sqlite"; }

  std::vector<std::string> run_args(const std::string& subject, bool resume) const {
    std::vector<std::string> a{"run",    protocol().string(), "--subject",
                               subject,  "--windowed",        "--virtual-subject",
                               "--fast", "--store",           store().string()};
    if (resume) a.push_back("--resume");
    return a;
  }

  /// A whole session without faults: the reference duration.
  double reference_run() {
    const auto t0 = Wall::now();
    const Child c = spawn_persuade(run_args("REF", false), dir_ / "ref");
    const int status = wait_for(c);
    if (status != 0) throw RunError("reference run failed: " + read_file(c.err));
    return std::chrono::duration<double>(Wall::now() - t0).count();
  }

  /// Runs the session again (resume, or fresh when nothing was recorded).
  void resume(Outcome& o, const std::string& subject, const std::string& stem) {
    Child c = spawn_persuade(run_args(subject, true), dir_ / stem);
    int status = wait_for(c);
    const std::string err = read_file(c.err);
    if (status == 2 && err.find("has no session to resume") != std::string::npos) {
      c = spawn_persuade(run_args(subject, false), dir_ / (stem + "-fresh"));
      status = wait_for(c);
    }
    o.require(status == 0,
              "resumed run failed (exit " + std::to_string(status) + "): " + read_file(c.err));
  }

  Outcome kill_and_resume(std::uint64_t seed, double full_s, std::string& detail) {
    Outcome o;
    std::mt19937_64 rng(seed);
    // Runs vary with the machine's load: stay inside the shortest likely run
    // so that almost every seed kills a running session.
    const double kill_after_s = std::uniform_real_distribution<double>(0.05, 0.7 * full_s)(rng);
    const std::string subject = "K" + std::to_string(seed);
    const Child c = spawn_persuade(run_args(subject, false), dir_ / ("kill-" + subject));
    const auto t0 = Wall::now();
    std::optional<Seen> seen;
    bool exited = false;
    while (std::chrono::duration<double>(Wall::now() - t0).count() < kill_after_s) {
      if (auto now = look(store(), subject)) seen = now;
      int status = 0;
      if (::waitpid(c.pid, &status, WNOHANG) == c.pid) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!exited) {
      ::kill(c.pid, SIGKILL);
      wait_for(c);
    }
    detail = "killed at " + std::to_string(kill_after_s).substr(0, 5) + " s, " +
             std::to_string(seen ? seen->samples : 0) + " samples seen committed" +
             (exited ? " (run had finished)" : "");
    resume(o, subject, "resume-" + subject);
    check_store_after(o, store(), subject, seen, true);
    return o;
  }

  Outcome full_disk(std::uint64_t seed, std::int64_t store_bytes, std::string& detail) {
    Outcome o;
    std::mt19937_64 rng(seed);
    // A budget from "full at once" to past a whole session's writes.
    const std::int64_t limit =
        std::uniform_int_distribution<std::int64_t>(0, store_bytes * 3 / 2)(rng);
    const std::string subject = "D" + std::to_string(seed);
    const Child c = spawn_persuade(run_args(subject, false), dir_ / ("disk-" + subject),
                                   {{"PERSUADE_STORE_FAULT_WRITE_LIMIT", std::to_string(limit)}});
    const int status = wait_for(c);
    const std::string err = read_file(c.err);
    require_one_line_error(o, status, err, store().string());
    const std::optional<Seen> seen = look(store(), subject);
    detail = "write budget " + std::to_string(limit) + " B: exit " + std::to_string(status) + ", " +
             std::to_string(seen ? seen->samples : 0) + " samples kept";
    resume(o, subject, "disk-resume-" + subject);
    check_store_after(o, store(), subject, seen, true);
    return o;
  }

  Outcome corrupt(std::uint64_t seed, const std::string& good, std::string& detail) {
    Outcome o;
    std::mt19937_64 rng(seed);
    std::string bytes = good;
    if (seed % 2 == 0) {
      bytes.resize(std::uniform_int_distribution<std::size_t>(0, good.size() - 1)(rng));
      detail = "truncated to " + std::to_string(bytes.size()) + " B";
    } else {
      const int runs = std::uniform_int_distribution<int>(1, 8)(rng);
      for (int r = 0; r < runs; ++r) {
        const std::size_t at = std::uniform_int_distribution<std::size_t>(0, bytes.size() - 1)(rng);
        const std::size_t n = std::min<std::size_t>(
            bytes.size() - at, std::uniform_int_distribution<std::size_t>(1, 64)(rng));
        for (std::size_t i = 0; i < n; ++i) bytes[at + i] = static_cast<char>(rng());
      }
      detail = std::to_string(runs) + " runs of random bytes";
    }
    const fs::path file = dir_ / ("corrupt-" + std::to_string(seed) + ".sqlite");
    write_file(file, bytes);
    const fs::path export_dir = dir_ / ("export-" + std::to_string(seed));
    int statuses[2] = {0, 0};
    const std::vector<std::vector<std::string>> commands{
        {"store", "info", file.string(), "--check", "full"},
        {"export", "csv", file.string(), "-o", export_dir.string(), "--quiet"}};
    for (std::size_t k = 0; k < commands.size(); ++k) {
      const Child c = spawn_persuade(commands[k], dir_ / ("corrupt-cmd-" + std::to_string(k)));
      statuses[k] = wait_for(c);
      require_one_line_error(o, statuses[k], read_file(c.err), file.string());
    }
    o.require(read_file(file) == bytes, "the corrupted store was modified");
    if (statuses[1] != 0) o.require(!fs::exists(export_dir), "export left output behind");
    detail += ": store info exit " + std::to_string(statuses[0]) + ", export exit " +
              std::to_string(statuses[1]);
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(file.string() + suffix);
    fs::remove_all(export_dir);
    return o;
  }

 private:
  fs::path dir_;
};

}  // namespace

int main(int argc, char** argv) {
  int seeds = 50;
  std::uint64_t first_seed = 1;
  std::vector<std::string> modes;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds" && i + 1 < argc)
      seeds = std::stoi(argv[++i]);
    else if (a == "--first-seed" && i + 1 < argc)
      first_seed = std::stoull(argv[++i]);
    else if (a == "kill" || a == "disk" || a == "corrupt")
      modes.push_back(a);
    else {
      std::fprintf(stderr,
                   "usage: fault_bench [--seeds N] [--first-seed S] [kill|disk|corrupt ...]\n");
      return 2;
    }
  }
  if (modes.empty()) modes = {"kill", "disk", "corrupt"};
  char dir_template[] = "/tmp/persuade-faults-XXXXXX";
  const fs::path dir = ::mkdtemp(dir_template);
  int failures = 0;
  try {
    Bench bench(dir);
    const double full_s = bench.reference_run();
    const std::string good_store = read_file(bench.store());
    std::printf("reference session: %.1f s wall, store %zu bytes\n", full_s, good_store.size());
    for (const std::string& mode : modes) {
      int passed = 0;
      for (int k = 0; k < seeds; ++k) {
        const std::uint64_t seed = first_seed + static_cast<std::uint64_t>(k);
        std::string detail;
        const Outcome o =
            mode == "kill" ? bench.kill_and_resume(seed, full_s, detail)
            : mode == "disk"
                ? bench.full_disk(seed, static_cast<std::int64_t>(good_store.size()), detail)
                : bench.corrupt(seed, good_store, detail);
        std::printf("%s seed %llu: %s: %s\n", mode.c_str(), static_cast<unsigned long long>(seed),
                    detail.c_str(), o.problem.empty() ? "ok" : ("FAILED: " + o.problem).c_str());
        std::fflush(stdout);
        if (o.problem.empty())
          ++passed;
        else
          ++failures;
      }
      std::printf("%s: %d of %d runs kept every rule\n", mode.c_str(), passed, seeds);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "fault_bench: %s\n", e.what());
    failures = 1;
  }
  fs::remove_all(dir);
  return failures == 0 ? 0 : 1;
}
