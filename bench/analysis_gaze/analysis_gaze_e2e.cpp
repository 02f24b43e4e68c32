// End-to-end driver: writes a 10 M-sample gaze TSV and times
// `persuade fixations` on it (parsing + detection + writing FIXATIONS.tsv),
// best of three. Target (docs/fixations.md): >= 10 M samples/s.
// Baselines in the same run: reading the file once (the I/O floor), and
// the same command confined to one CPU (`taskset -c 0`: the parse then runs
// on one thread).
//
// analysis_gaze_e2e [SAMPLES] [DIR]    (defaults: 10000000, the system temp dir)
#include <fcntl.h>
#include <sched.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "synthetic_gaze.hpp"

extern char** environ;
namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void write_tsv(const fs::path& path, const persuade::GazeTrace& t) {
  std::string out = "time_us\tx_px\ty_px\tpupil\tvalid\n";
  out.reserve(t.size() * 36);
  char buf[64];
  const auto num = [&](double v, int decimals) {
    if (!(v == v)) {
      out += "nan";
      return;
    }
    auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
    out.append(buf, static_cast<std::size_t>(r.ptr - buf));
  };
  for (std::size_t i = 0; i < t.size(); ++i) {
    auto r = std::to_chars(buf, buf + sizeof buf, t.time_us[i]);
    out.append(buf, static_cast<std::size_t>(r.ptr - buf));
    out += '\t';
    num(t.x_px[i], 2);
    out += '\t';
    num(t.y_px[i], 2);
    out += '\t';
    num(t.pupil[i], 1);
    out += t.valid[i] ? "\t1\n" : "\t0\n";
  }
  std::ofstream(path, std::ios::binary).write(out.data(), static_cast<std::streamsize>(out.size()));
}

struct Timing {
  double wall_s = 1e30;
  double cpu_s = 1e30;  ///< user + system time of the child
  void keep_best(const Timing& o) {
    wall_s = std::min(wall_s, o.wall_s);
    cpu_s = std::min(cpu_s, o.cpu_s);
  }
};

// Runs the child on the first CPU of this process's affinity mask only
// (one_cpu) or on all of them.
Timing run(const std::vector<std::string>& args, bool one_cpu = false) {
  cpu_set_t all;
  CPU_ZERO(&all);
  ::sched_getaffinity(0, sizeof all, &all);
  if (one_cpu) {
    cpu_set_t one;
    CPU_ZERO(&one);
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &all)) {
        CPU_SET(c, &one);
        break;
      }
    }
    ::sched_setaffinity(0, sizeof one, &one);  // inherited by the child
  }
  std::vector<std::string> storage{PERSUADE_EXE};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
    std::perror("posix_spawn");
    std::exit(1);
  }
  ::sched_setaffinity(0, sizeof all, &all);
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  Timing timing;
  timing.wall_s = seconds_since(start);
  const auto tv = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  timing.cpu_s = tv(usage.ru_utime) + tv(usage.ru_stime);
  posix_spawn_file_actions_destroy(&actions);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "persuade failed (status %d)\n", status);
    std::exit(1);
  }
  return timing;
}

double read_once(const fs::path& path) {
  const auto start = std::chrono::steady_clock::now();
  const int fd = ::open(path.c_str(), O_RDONLY);
  std::vector<char> buf(1 << 20);
  std::size_t total = 0;
  for (ssize_t r; (r = ::read(fd, buf.data(), buf.size())) > 0;)
    total += static_cast<std::size_t>(r);
  ::close(fd);
  if (total == 0) std::exit(1);
  return seconds_since(start);
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t samples = argc > 1 ? std::stoull(argv[1]) : 10'000'000;
  const fs::path dir = fs::path(argc > 2 ? argv[2] : fs::temp_directory_path().string()) /
                       ("persuade-e2e-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path gaze = dir / "gaze.tsv";
  std::printf("writing %zu samples to %s ...\n", samples, gaze.c_str());
  write_tsv(gaze, persuade::bench::synthetic_gaze(samples));
  const double mb = static_cast<double>(fs::file_size(gaze)) / 1e6;

  double read_best = 1e30;
  Timing fix, fix_one_cpu, labels;
  for (int rep = 0; rep < 3; ++rep) {
    read_best = std::min(read_best, read_once(gaze));
    fix_one_cpu.keep_best(
        run({"fixations", gaze.string(), "-o", (dir / "fix.tsv").string()}, true));
    fix.keep_best(run({"fixations", gaze.string(), "-o", (dir / "fix.tsv").string()}));
    labels.keep_best(run({"fixations", gaze.string(), "-o", (dir / "fix.tsv").string(),
                          "--labels-out", (dir / "labels.tsv").string()}));
  }
  const double n = static_cast<double>(samples);
  // On a shared machine wall time includes waiting for a core; CPU time
  // (user + system of the child, single-threaded) is the one-core figure.
  std::printf("file: %.1f MB, %zu samples; best of 3\n", mb, samples);
  std::printf("baseline read() of the file:   wall %7.3f s  %7.1f M samples/s  %6.0f MB/s\n",
              read_best, n / read_best / 1e6, mb / read_best);
  const auto line = [&](const char* name, const Timing& t) {
    std::printf(
        "%-30s wall %7.3f s  %7.1f M samples/s | cpu %7.3f s  %7.1f M samples/s  %6.0f MB/s\n",
        name, t.wall_s, n / t.wall_s / 1e6, t.cpu_s, n / t.cpu_s / 1e6, mb / t.cpu_s);
  };
  line("persuade fixations, one CPU:", fix_one_cpu);
  line("persuade fixations:", fix);
  line("  ... --labels-out:", labels);
  std::printf(
      "target: >= 10 M samples/s end to end; wall(one CPU) / wall(all CPUs) %.2f; "
      "cpu(fixations) / read() %.1f\n",
      fix_one_cpu.wall_s / fix.wall_s, fix.cpu_s / read_best);
  fs::remove_all(dir);
  return 0;
}
