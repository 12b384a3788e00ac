#pragma once
// Each subcommand registers its options on the parser and returns the function to run.
#include <CLI/CLI.hpp>
#include <functional>

namespace nbv_cli {

/// Runs a parsed subcommand; returns the process exit code.
using Command = std::function<int()>;

Command addExplore(CLI::App& app);
Command addPlan(CLI::App& app);
Command addBench(CLI::App& app);
Command addWorlds(CLI::App& app);

/// Exit code of a subcommand whose work is not built yet.
int notAvailableYet(const char* subcommand);

}  // namespace nbv_cli
