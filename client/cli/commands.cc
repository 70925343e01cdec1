#include "client/cli/commands.h"

#include <cstdio>
#include <map>

#include "core/base/error.h"

namespace ulysse::cli {
namespace {
std::map<CLI::App*, CommandRunner>& Runners() {
  static std::map<CLI::App*, CommandRunner> runners;
  return runners;
}
}  // namespace

void AddCommand(CLI::App* sub, CommandRunner run) { Runners()[sub] = std::move(run); }

// Defined in their own files.
void RegisterDetectCommand(CLI::App& app);

void RegisterCommands(CLI::App& app) {
  (void)app;
}

int RunSelected(CLI::App& app) {
  for (auto& [sub, run] : Runners()) {
    if (sub->parsed()) {
      try {
        return run();
      } catch (const ulysse::Error& e) {
        std::fprintf(stderr, "ulysse %s: %s\n", sub->get_name().c_str(), e.what());
        return kExitBadInput;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "ulysse %s: %s\n", sub->get_name().c_str(), e.what());
        return kExitBadInput;
      }
    }
  }
  std::fprintf(stderr, "ulysse: no command given (see --help)\n");
  (void)app;
  return kExitBadInput;
}

}  // namespace ulysse::cli
