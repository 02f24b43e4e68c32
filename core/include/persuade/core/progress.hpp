#pragma once
// Progress reporting from long library work. Libraries never print: they call
// a Progress sink that app/ implements (a terminal status line) or ignores.
#include <cstdint>
#include <string_view>

namespace persuade {

class Progress {
 public:
  virtual ~Progress() = default;
  /// A new stage starts; total is the number of steps (0 when unknown).
  virtual void stage(std::string_view name, std::int64_t total) = 0;
  /// `done` steps of the current stage are complete.
  virtual void advance(std::int64_t done) = 0;
  /// A line worth showing the user (a warning, a summary).
  virtual void note(std::string_view line) = 0;
};

/// A sink that ignores everything.
class NullProgress final : public Progress {
 public:
  void stage(std::string_view, std::int64_t) override {}
  void advance(std::int64_t) override {}
  void note(std::string_view) override {}
};

}  // namespace persuade
