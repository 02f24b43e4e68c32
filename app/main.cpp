// The persuade executable: command wiring only. Library code throws
// persuade::Error; this file turns it into "persuade: <message>" on stderr and
// the exit status (2 bad input, 1 failure of the run).
#include <malloc.h>

#include <cstdio>
#include <exception>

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
    std::fprintf(stderr, "persuade: %s\n", e.what());
    std::fprintf(stderr, "Run 'persuade --help' for the list of commands.\n");
    return 2;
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
