#pragma once
#include <string_view>

namespace persuade {
/// The program version, "MAJOR.MINOR.PATCH".
std::string_view version();
}  // namespace persuade
