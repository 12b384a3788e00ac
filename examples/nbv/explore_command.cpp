#include <memory>
#include <string>

#include "commands.hpp"

namespace nbv_cli {

namespace {
struct ExploreOptions {
  std::string world;
  std::string planner = "particle";
  unsigned seed = 1;
  std::string backend = "auto";
  std::string config;
  std::string out = "out/explore";
};
}  // namespace

Command addExplore(CLI::App& app) {
  auto opt = std::make_shared<ExploreOptions>();
  app.add_option("--world", opt->world, "embedded world name or world file (default: urban)");
  app.add_option("--planner", opt->planner, "exploration strategy")
      ->check(CLI::IsMember({"particle", "frontier", "nbvp"}));
  app.add_option("--seed", opt->seed, "random seed");
  app.add_option("--backend", opt->backend, "particle backend")
      ->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  app.add_option("--config", opt->config, "mission YAML")->check(CLI::ExistingFile);
  app.add_option("--out", opt->out, "output folder");
  return [opt] { return notAvailableYet("explore"); };
}

}  // namespace nbv_cli
