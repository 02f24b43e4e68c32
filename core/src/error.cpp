#include "persuade/core/error.hpp"

namespace persuade {

std::string SourceLocation::to_string() const {
  std::string out = file;
  if (line) {
    if (!out.empty()) out += ':';
    out += std::to_string(*line);
    if (column) out += ':' + std::to_string(*column);
  }
  return out;
}

namespace {
std::string full_message(const SourceLocation& location, const std::string& message) {
  const std::string where = location.to_string();
  return where.empty() ? message : where + ": " + message;
}
}  // namespace

Error::Error(ExitStatus status, SourceLocation location, const std::string& message)
    : std::runtime_error(full_message(location, message)),
      status_(status),
      location_(std::move(location)),
      message_(message) {}

}  // namespace persuade
