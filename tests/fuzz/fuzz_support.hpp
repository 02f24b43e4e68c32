#pragma once
// Shared pieces of the fuzz harnesses (tests/fuzz/*_fuzz.cpp).
//
// Every harness defines LLVMFuzzerTestOneInput. It is linked either with
// libFuzzer (clang, -DPERSUADE_FUZZ=ON, see docs/reliability.md) or with
// replay_main.cpp, which runs every file of a seed corpus once (a ctest).
//
// The contract checked for every parser: outside bytes either parse into a
// value that satisfies the parser's documented invariants, or raise a
// persuade::Error whose message starts with the input's name (the one-line
// "file:line: what" the commands print). Anything else - a crash, a
// sanitizer report, another exception type, a broken invariant - aborts.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "persuade/core/error.hpp"

namespace persuade::fuzz {

[[noreturn]] inline void fail(const char* what, const char* file, int line) {
  std::fprintf(stderr, "fuzz invariant failed: %s (%s:%d)\n", what, file, line);
  std::abort();
}

#define PERSUADE_FUZZ_CHECK(condition) \
  ((condition) ? void(0) : ::persuade::fuzz::fail(#condition, __FILE__, __LINE__))

/// The error a command would print must name the input it is about.
inline void check_error_names_source(const Error& error, std::string_view source_name) {
  const std::string_view what = error.what();
  if (what.substr(0, source_name.size()) != source_name) {
    std::fprintf(stderr, "error does not name '%.*s': %s\n", int(source_name.size()),
                 source_name.data(), error.what());
    std::abort();
  }
}

/// Equal as stored bits (NaN equals NaN, -0 differs from +0): what an exact
/// round trip must preserve.
inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace persuade::fuzz
