#pragma once
// Each subcommand registers its options on the parser and returns the function to run.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "mission/world_loading.hpp"
#include "nbv/params.hpp"

namespace nbv_cli {

/// Runs a parsed subcommand; returns the process exit code.
using Command = std::function<int()>;

Command addExplore(CLI::App& app);
Command addPlan(CLI::App& app);
Command addBench(CLI::App& app);
Command addWorlds(CLI::App& app);

/// --up-axis, --units, --scale, --box, --home, --floor: a world file's settings (`nbv explore`,
/// `nbv worlds --observable`).
void addWorldOptions(CLI::App& app, mission::WorldOptions& options);

/// The particle backend named by `--backend` (auto, cpu, cuda: checked by the parser).
nbv::Backend parseBackend(const std::string& name);

}  // namespace nbv_cli
