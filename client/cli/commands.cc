#include "client/cli/commands.h"

#include <cstdio>
#include <vector>

#include "core/base/error.h"

namespace ulysse::cli {
namespace {
std::vector<CommandFactory>& Factories() {
  static std::vector<CommandFactory> factories;
  return factories;
}
std::vector<Command>& Commands() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace

bool RegisterCommand(CommandFactory factory) {
  Factories().push_back(std::move(factory));
  return true;
}

void RegisterCommands(CLI::App& app) {
  for (auto& factory : Factories()) Commands().push_back(factory(app));
}

int RunSelected(CLI::App& app) {
  for (auto& command : Commands()) {
    if (!command.sub->parsed()) continue;
    try {
      return command.run();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "ulysse %s: %s\n", command.sub->get_name().c_str(), e.what());
      return kExitBadInput;
    }
  }
  std::fprintf(stderr, "ulysse: no command given (see %s --help)\n", app.get_name().c_str());
  return kExitBadInput;
}

}  // namespace ulysse::cli
