#include <spdlog/spdlog.h>

#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "mission/exploration_mission.hpp"
#include "mission/explore_outputs.hpp"
#include "mission/mission_config.hpp"
#include "mission/progress.hpp"
#include "sim_world/catalog.hpp"

namespace nbv_cli {

namespace {
struct ExploreOptions {
  std::string world;
  std::string planner = "particle";
  std::uint64_t seed = 1;
  std::string backend = "auto";
  std::string config;
  std::string out = "out/explore";
  bool print_config = false;
};

/// An embedded world by name, else a world file.
sim_world::World loadWorld(const std::string& name_or_file, std::uint64_t seed) {
  const std::string name = name_or_file.empty() ? sim_world::defaultWorldName() : name_or_file;
  for (const auto& entry : sim_world::catalog()) {
    if (entry.name == name) return sim_world::World::procedural(name, static_cast<unsigned>(seed));
  }
  return sim_world::World::fromFile(name);
}

nbv::Backend parseBackend(const std::string& s) {
  return s == "cpu" ? nbv::Backend::Cpu : s == "cuda" ? nbv::Backend::Cuda : nbv::Backend::Auto;
}
}  // namespace

Command addExplore(CLI::App& app) {
  auto opt = std::make_shared<ExploreOptions>();
  app.add_option("--world", opt->world,
                 "embedded world name (see `nbv worlds`) or a world file (.stl .obj .ply .pcd)");
  app.add_option("--planner", opt->planner, "exploration strategy")
      ->check(CLI::IsMember({"particle", "frontier", "nbvp"}));
  CLI::Option* seed = app.add_option("--seed", opt->seed, "random seed (overrides mission.seed)");
  CLI::Option* backend = app.add_option("--backend", opt->backend, "particle backend")
                             ->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  app.add_option("--config", opt->config, "mission YAML (see --print-config)");
  app.add_option("--out", opt->out, "output folder");
  app.add_flag("--print-config", opt->print_config,
               "print the mission YAML with every key, its documentation and value, and exit");
  return [opt, seed, backend] {
    mission::MissionConfig config =
        opt->config.empty() ? mission::MissionConfig{} : mission::loadMissionConfig(opt->config);
    if (opt->print_config) {
      std::fputs(mission::missionConfigSection(config).dump("nbv mission configuration").c_str(), stdout);
      return 0;
    }
    if (seed->count() > 0) config.mission.seed = opt->seed;
    if (backend->count() > 0) config.particle.backend = parseBackend(opt->backend);
    const sim_world::World world = loadWorld(opt->world, config.mission.seed);
    spdlog::info("explore: world {}, planner {}, seed {}", world.name(), opt->planner,
                 config.mission.seed);

    mission::ExplorationMission run(config, world, opt->planner);
    mission::ProgressBar bar("explore", config.mission.flight_time_budget_s);
    const mission::MissionResult result =
        run.run([&](double t, const mission::CoverageSample& c, int round) {
          char note[96];
          std::snprintf(note, sizeof note, "round %d  surface %.1f%%  volume %.1f%%", round,
                        100.0 * c.surface, 100.0 * c.volume);
          bar.update(t, note);
        });
    bar.finish();
    mission::writeExploreOutputs(opt->out, result, run, world);
    spdlog::info("explore: {} after {:.0f} s of flight, surface coverage {:.1f}%, {} rounds, "
                 "{} collisions; outputs in {}",
                 result.termination, result.flight_time_s, 100.0 * result.coverage.last().surface,
                 result.rounds, result.collisions, opt->out);
    return result.collisions == 0 ? 0 : 3;
  };
}

}  // namespace nbv_cli
