#pragma once
// Subcommand registry of the `ulysse` CLI. Each *_command.cc defines one
// Register...Command and is listed in commands.cc.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace ulysse::cli {

// Exit codes: 0 success, 1 the job ran but failed (e.g. no pose), 2 bad
// argument or unreadable input (one line on stderr says which).
constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

// A command adds its subcommand and options to `app` and returns the function
// that runs it once parsing succeeded.
using CommandRunner = std::function<int()>;
void AddCommand(CLI::App* sub, CommandRunner run);

void RegisterCommands(CLI::App& app);
// Runs the selected subcommand; ulysse::Error and std::exception become one
// line on stderr and exit 2.
int RunSelected(CLI::App& app);

}  // namespace ulysse::cli
