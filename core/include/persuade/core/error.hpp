#pragma once
// Error policy for every persuade library.
//
// Library code never prints or exits. It throws:
//   - InputError for bad input (malformed file, impossible parameter, missing
//     file): the command line exits with status 2;
//   - RunError for a failure of the run itself (device gone, disk full):
//     exit status 1.
// what() is the full one-line message, already prefixed with the location
// ("file:line:column: ...") when one is known; app/ prints it after
// "persuade: ".
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace persuade {

enum class ExitStatus : int { ok = 0, failure = 1, bad_input = 2 };

/// Where in an input something went wrong. Line and column are 1-based.
struct SourceLocation {
  std::string file;
  std::optional<std::int64_t> line;
  std::optional<std::int64_t> column;

  /// "file:line:column", "file:line", "file" or "" when nothing is known.
  std::string to_string() const;
};

class Error : public std::runtime_error {
 public:
  Error(ExitStatus status, SourceLocation location, const std::string& message);
  ExitStatus status() const noexcept { return status_; }
  const SourceLocation& location() const noexcept { return location_; }
  /// The message without the location prefix.
  const std::string& message() const noexcept { return message_; }

 private:
  ExitStatus status_;
  SourceLocation location_;
  std::string message_;
};

/// Bad input: exit status 2.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message) : InputError(SourceLocation{}, message) {}
  InputError(SourceLocation location, const std::string& message)
      : Error(ExitStatus::bad_input, std::move(location), message) {}
};

/// A failure of the run (I/O, device, resource): exit status 1.
class RunError : public Error {
 public:
  explicit RunError(const std::string& message) : RunError(SourceLocation{}, message) {}
  RunError(SourceLocation location, const std::string& message)
      : Error(ExitStatus::failure, std::move(location), message) {}
};

}  // namespace persuade
