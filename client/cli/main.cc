// The `ulysse` command line: one subcommand per file (cli/*_command.cc), each
// registering itself here.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "client/cli/commands.h"
#include "core/base/large_buffers.h"

int main(int argc, char** argv) {
  ulysse::KeepLargeBuffersInHeap();  // track, stream and replay handle a frame after another
  CLI::App app{"ulysse: model-based localization of a robot from straight edges"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "ulysse 0.1.0");
  ulysse::cli::RegisterCommands(app);
  // A word that names no command gets its own message (CLI11 would only say
  // that a subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    try {
      app.get_subcommand(argv[1]);
    } catch (const CLI::OptionNotFound&) {
      std::fprintf(stderr, "ulysse: unknown command '%s' (see ulysse --help)\n", argv[1]);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ulysse: %s\n", e.what());
    return 2;
  }
  return ulysse::cli::RunSelected(app);
}
