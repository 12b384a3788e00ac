// nbv: particle next-best-view exploration planner for UAV mapping.
#include <spdlog/spdlog.h>

#include <exception>
#include <map>

#include "commands.hpp"

namespace nbv_cli {
nbv::Backend parseBackend(const std::string& name) {
  return name == "cpu" ? nbv::Backend::Cpu : name == "cuda" ? nbv::Backend::Cuda : nbv::Backend::Auto;
}
}  // namespace nbv_cli

int main(int argc, char** argv) {
  CLI::App app{"nbv: particle next-best-view exploration planner for autonomous UAV mapping"};
  app.set_version_flag("--version", std::string("nbv ") + NBV_VERSION);
  app.require_subcommand(1);

  std::map<const CLI::App*, nbv_cli::Command> commands;
  auto add = [&](const char* name, const char* help, auto registrar) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands[sub] = registrar(*sub);
  };
  add("explore", "closed-loop exploration of a simulated world", nbv_cli::addExplore);
  add("plan", "NBVs, route and flight-controller missions from a recorded cloud", nbv_cli::addPlan);
  add("bench", "per-step timings of the particle simulation", nbv_cli::addBench);
  add("worlds", "list the embedded worlds", nbv_cli::addWorlds);

  CLI11_PARSE(app, argc, argv);
  try {
    for (const auto& [sub, run] : commands) {
      if (sub->parsed()) return run();
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 1;
}
