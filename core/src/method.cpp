#include "persuade/core/method.hpp"

#include "persuade/core/error.hpp"

namespace persuade {

Method parse_method(std::string_view text) {
  if (text == "original" || text == "none") return Method::original;
  if (text == "gaussian") return Method::gaussian;
  if (text == "persuasion") return Method::persuasion;
  throw InputError("unknown method '" + std::string(text) +
                   "' (expected original, gaussian or persuasion)");
}

std::string_view to_string(Method m) {
  switch (m) {
    case Method::original: return "original";
    case Method::gaussian: return "gaussian";
    case Method::persuasion: return "persuasion";
  }
  return "original";
}

}  // namespace persuade
