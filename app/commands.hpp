#pragma once
// Every command group registers its subcommands on the root CLI::App.
#include <CLI/CLI.hpp>

namespace persuade::app {
#define PERSUADE_COMMANDS(function) void function(CLI::App& root);
#include "commands.def"
#undef PERSUADE_COMMANDS
}  // namespace persuade::app
