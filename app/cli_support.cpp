#include "cli_support.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>

namespace persuade::app {
namespace {

class TerminalProgress final : public Progress {
 public:
  void stage(std::string_view name, std::int64_t total) override {
    finish_line();
    name_ = std::string(name);
    total_ = total;
    started_ = std::chrono::steady_clock::now();
    last_draw_ = {};
    draw(0, true);
  }
  void advance(std::int64_t done) override { draw(done, false); }
  void note(std::string_view line) override {
    finish_line();
    std::fprintf(stderr, "%.*s\n", static_cast<int>(line.size()), line.data());
  }
  ~TerminalProgress() override { finish_line(); }

 private:
  void draw(std::int64_t done, bool force) {
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_draw_ < std::chrono::milliseconds(100) && done != total_) return;
    last_draw_ = now;
    const double seconds = std::chrono::duration<double>(now - started_).count();
    if (total_ > 0) {
      std::fprintf(stderr, "\r\033[K%s: %lld/%lld (%.0f%%) %.1fs", name_.c_str(),
                   static_cast<long long>(done), static_cast<long long>(total_),
                   100.0 * static_cast<double>(done) / static_cast<double>(total_), seconds);
    } else {
      std::fprintf(stderr, "\r\033[K%s: %lld %.1fs", name_.c_str(), static_cast<long long>(done),
                   seconds);
    }
    std::fflush(stderr);
    line_open_ = true;
  }
  void finish_line() {
    if (line_open_) std::fputc('\n', stderr);
    line_open_ = false;
  }

  std::string name_;
  std::int64_t total_ = 0;
  std::chrono::steady_clock::time_point started_{};
  std::chrono::steady_clock::time_point last_draw_{};
  bool line_open_ = false;
};

}  // namespace

std::unique_ptr<Progress> make_terminal_progress(bool quiet) {
  if (quiet || !::isatty(STDERR_FILENO)) return std::make_unique<NullProgress>();
  return std::make_unique<TerminalProgress>();
}

void print_json(const nlohmann::json& value) {
  // nlohmann prints doubles in the shortest form that round-trips, i.e. at
  // full precision (up to 17 significant digits).
  std::cout << value.dump() << '\n';
  std::cout.flush();
}

}  // namespace persuade::app
