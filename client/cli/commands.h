#pragma once
// Subcommand registry of the `ulysse` CLI. Each *_command.cc registers itself:
//
//   static const bool kRegistered = ulysse::cli::RegisterCommand([](CLI::App& app) {
//     auto* sub = app.add_subcommand("detect", "...");
//     auto opts = std::make_shared<Options>();
//     sub->add_option(...);
//     return ulysse::cli::Command{sub, [opts] { return RunDetect(*opts); }};
//   });
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace ulysse::cli {

// Exit codes: 0 success, 1 the job ran but failed (e.g. no pose found), 2 bad
// argument or unreadable input (one line on stderr says which).
constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};
using CommandFactory = std::function<Command(CLI::App&)>;

bool RegisterCommand(CommandFactory factory);

void RegisterCommands(CLI::App& app);
// Runs the selected subcommand; ulysse::Error and std::exception become one
// line on stderr and exit 2.
int RunSelected(CLI::App& app);

}  // namespace ulysse::cli
