#include <iostream>

#include "commands.hpp"
#include "persuade/core/version.hpp"

namespace persuade::app {

void register_version_command(CLI::App& root) {
  auto* cmd = root.add_subcommand("version", "Print the program version");
  cmd->callback([] { std::cout << "persuade " << persuade::version() << '\n'; });
}

}  // namespace persuade::app
