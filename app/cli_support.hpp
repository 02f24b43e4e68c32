#pragma once
// Helpers shared by the command implementations in app/.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "persuade/core/progress.hpp"

namespace persuade::app {

/// A Progress sink that draws a status line on stderr when stderr is a
/// terminal, and stays silent otherwise (logs, CI, --json runs).
std::unique_ptr<Progress> make_terminal_progress(bool quiet = false);

/// Prints one JSON object on stdout (the --json contract) with 17
/// significant digits for doubles.
void print_json(const nlohmann::json& value);

/// Exception thrown by a command to end with a given exit status after it
/// has printed its own output (e.g. "validation failed" summaries).
struct ExitRequest {
  int status;
};

}  // namespace persuade::app
