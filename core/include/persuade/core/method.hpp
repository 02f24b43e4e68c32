#pragma once
// The three stimulus conditions of the paper's study.
#include <array>
#include <string>
#include <string_view>

namespace persuade {

enum class Method { original, gaussian, persuasion };

inline constexpr std::array<Method, 3> kAllMethods{Method::original, Method::gaussian,
                                                   Method::persuasion};

/// "original", "gaussian", "persuasion". Throws InputError on anything else
/// ("none" is accepted as an alias of original, as in the paper's tables).
Method parse_method(std::string_view text);
std::string_view to_string(Method m);

}  // namespace persuade
