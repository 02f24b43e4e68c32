#include "persuade/core/version.hpp"

namespace persuade {
std::string_view version() { return PERSUADE_VERSION; }
}  // namespace persuade
