// The `ulysse` command line: one subcommand per file (cli/*_command.cc), each
// registering itself here.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "client/cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"ulysse: model-based localization of a robot from straight edges"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "ulysse 0.1.0");
  ulysse::cli::RegisterCommands(app);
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
