// The persuade executable: command wiring only. Library code throws
// persuade::Error; this file turns it into "persuade: <message>" on stderr and
// the exit status (2 bad input, 1 failure of the run).
#include <malloc.h>

#include <cstdio>
#include <exception>
#include <string>

#include "cli_support.hpp"
#include "commands.hpp"
#include "persuade/core/error.hpp"
#include "persuade/core/version.hpp"

namespace {

// glibc reads GLIBC_TUNABLES only at process start, so the renderer's
// preferred malloc behaviour is set here instead: keep big buffers out of
// mmap and do not trim, which makes llvmpipe about 4x faster (page faults
// dominate otherwise).
void tune_malloc_for_renderer() {
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
}

// The innermost command the user named ("persuade mesh"), for messages.
CLI::App* innermost_command(CLI::App& root, std::string& name) {
  CLI::App* at = &root;
  name = "persuade";
  for (;;) {
    const auto parsed = at->get_subcommands();
    if (parsed.empty()) return at;
    at = parsed.front();
    name += " " + at->get_name();
  }
}

std::string command_names(CLI::App& app) {
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  return names;
}

// CLI11's messages name neither the command nor the choices ("A subcommand
// is required" for `persuade frobnicate` as for `persuade mesh`).
int report_parse_error(CLI::App& root, const CLI::ParseError& e) {
  std::string name;
  CLI::App* command = innermost_command(root, name);
  const auto extra = command->remaining();
  const bool wants_subcommand = command->get_require_subcommand_min() > 0 &&
                                command->get_subcommands().empty();
  if (wants_subcommand && !extra.empty()) {
    std::fprintf(stderr, "%s: unknown command '%s' (commands: %s)\n", name.c_str(),
                 extra.front().c_str(), command_names(*command).c_str());
  } else if (wants_subcommand) {
    std::fprintf(stderr, "%s: a command is required (commands: %s)\n", name.c_str(),
                 command_names(*command).c_str());
  } else {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
  }
  std::fprintf(stderr, "Run '%s --help' for details.\n", name.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  tune_malloc_for_renderer();
  CLI::App root{"persuade: persuasion filters and eye-tracking user studies "
                "(Kim & Varshney, TVCG 2008)",
                "persuade"};
  root.set_version_flag("--version", std::string(persuade::version()));
  root.require_subcommand(1);
  root.fallthrough(false);
#define PERSUADE_COMMANDS(function) persuade::app::function(root);
#include "commands.def"
#undef PERSUADE_COMMANDS

  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(root.help().c_str(), stdout);
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(root.help("", CLI::AppFormatMode::All).c_str(), stdout);
    return 0;
  } catch (const CLI::CallForVersion&) {
    std::printf("persuade %s\n", std::string(persuade::version()).c_str());
    return 0;
  } catch (const CLI::ParseError& e) {
    // Subcommand help ("persuade stats --help") arrives here too.
    if (e.get_exit_code() == 0) return root.exit(e);
    return report_parse_error(root, e);
  } catch (const persuade::Error& e) {
    std::fprintf(stderr, "persuade: %s\n", e.what());
    return static_cast<int>(e.status());
  } catch (const persuade::app::ExitRequest& r) {
    return r.status;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "persuade: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
