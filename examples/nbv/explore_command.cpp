#include <spdlog/spdlog.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mapping/cloud_io.hpp"
#include "mission/checkpoint.hpp"
#include "mission/exploration_mission.hpp"
#include "mission/explore_outputs.hpp"
#include "report/live_view.hpp"
#include "config/mission_config.hpp"
#include "report/progress.hpp"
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
  std::string resume;
  bool print_config = false;
  bool view = false;
  int view_port = 8765;
};

/// Mission time between live-view updates, s.
constexpr double kLiveViewInterval = 5.0;

/// An embedded world by name, else a world file.
sim_world::World loadWorld(const std::string& name_or_file, std::uint64_t seed) {
  const std::string name = name_or_file.empty() ? sim_world::defaultWorldName() : name_or_file;
  std::string names;
  for (const auto& entry : sim_world::catalog()) {
    if (entry.name == name) return sim_world::World::procedural(name, static_cast<unsigned>(seed));
    names += (names.empty() ? "" : ", ") + entry.name;
  }
  std::error_code ec;
  if (std::filesystem::path(name).extension().empty() && !std::filesystem::exists(name, ec))
    throw std::invalid_argument("--world '" + name + "' is neither an embedded world (" + names +
                                ") nor a world file");
  std::string ext = std::filesystem::path(name).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".las" || ext == ".laz") {  // sim_world reads no LAS: mapping's reader does
    const mapping::LoadedCloud cloud = mapping::loadCloud(name);
    std::vector<Eigen::Vector3d> points;
    points.reserve(cloud.points.size());
    for (const Eigen::Vector3f& p : cloud.points) points.push_back(p.cast<double>());
    return sim_world::World::fromCloud(name, points);
  }
  return sim_world::World::fromFile(name);
}

}  // namespace

Command addExplore(CLI::App& app) {
  auto opt = std::make_shared<ExploreOptions>();
  app.add_option("--world", opt->world,
                 "embedded world name (see `nbv worlds`) or a world file (.stl .obj .ply .pcd .las .laz)");
  app.add_option("--planner", opt->planner,
                 "exploration strategy: particle (the paper's NBVs), fuel (FUEL's frontier clusters and global tour), "
                 "frontier (nearest frontier) or nbvp (receding-horizon RRT)")
      ->check(CLI::IsMember({"particle", "fuel", "frontier", "nbvp"}));
  CLI::Option* seed = app.add_option("--seed", opt->seed, "random seed (overrides mission.seed)");
  CLI::Option* backend = app.add_option("--backend", opt->backend, "particle backend")
                             ->check(CLI::IsMember({"auto", "cpu", "cuda"}));
  app.add_option("--config", opt->config, "mission YAML (see --print-config)");
  app.add_option("--out", opt->out, "output folder");
  app.add_flag("--view", opt->view, "serve the report page on 127.0.0.1 and update it as the run goes");
  app.add_option("--view-port", opt->view_port, "port of the live view on 127.0.0.1")
      ->check(CLI::Range(1, 65535));
  CLI::Option* resume = app.add_option("--resume", opt->resume,
                 "go on from the last checkpoint of an earlier run's output folder (its world, planner, "
                 "seed and configuration; outputs stay there)");
  for (const char* other : {"--world", "--planner", "--seed", "--config", "--out"}) resume->excludes(other);
  app.add_flag("--print-config", opt->print_config,
               "print the mission YAML with every key, its documentation and value, and exit");
  return [opt, seed, backend] {
    std::optional<mission::LoadedCheckpoint> resumed;
    if (!opt->resume.empty()) {
      resumed = mission::loadCheckpoint(opt->resume);
      opt->out = opt->resume;
      opt->world = resumed->run.world;
      opt->planner = resumed->run.planner;
    }
    config::MissionConfig config = resumed ? resumed->config
                                    : opt->config.empty() ? config::MissionConfig{}
                                                          : config::loadMissionConfig(opt->config);
    if (opt->print_config) {
      std::fputs(config::missionConfigSection(config).dump("nbv mission configuration").c_str(), stdout);
      return 0;
    }
    if (seed->count() > 0) config.mission.seed = opt->seed;
    if (backend->count() > 0) config.particle.backend = parseBackend(opt->backend);
    const sim_world::World world = loadWorld(opt->world, config.mission.seed);
    spdlog::info("explore: world {}, planner {}, seed {}", world.name(), opt->planner,
                 config.mission.seed);

    mission::removeInterruptedWrites(opt->out);
    mission::ExplorationMission run(config, world, opt->planner);
    if (resumed) {
      spdlog::info("explore: resuming {} from its checkpoint after round {}", opt->resume,
                   resumed->snapshot.result.rounds);
      run.resumeFrom(std::move(resumed->snapshot), std::move(resumed->map), resumed->cloud);
    }
    // A world file is kept by its absolute path, so --resume works from any folder.
    const bool world_file = !opt->world.empty() && std::filesystem::exists(opt->world);
    const mission::RunIdentity identity{world_file ? std::filesystem::absolute(opt->world).string() : opt->world,
                                        opt->planner};
    const auto checkpoint = [&](const mission::MissionSnapshot& snapshot) {
      mission::saveCheckpoint(opt->out, identity, snapshot, run);
      mission::MissionResult so_far = snapshot.result;
      so_far.termination = "running (checkpoint after round " + std::to_string(so_far.rounds) + ")";
      mission::writeExploreOutputs(opt->out, so_far, run, world, /*png=*/false);
    };
    std::unique_ptr<report::LiveView> view;
    if (opt->view) {
      view = std::make_unique<report::LiveView>(report::LiveView::Options{opt->view_port, {}});
      view->start();
      spdlog::info("explore: live view at {}", view->url());
    }
    report::ProgressBar bar("explore", config.mission.flight_time_budget_s);
    double next_view_t = 0.0;
    const mission::MissionResult result = run.run([&](const mission::MissionResult& so_far) {
      const mission::CoverageSample c = so_far.coverage.last();
      char note[96];
      std::snprintf(note, sizeof note, "round %d  surface %.1f%%  volume %.1f%%", so_far.rounds,
                    100.0 * c.surface, 100.0 * c.volume);
      bar.update(c.t, note);
      if (view && c.t >= next_view_t) {
        next_view_t = c.t + kLiveViewInterval;
        view->update(mission::exploreReportData(so_far, run, world));
      }
    }, checkpoint);
    bar.finish();
    mission::writeExploreOutputs(opt->out, result, run, world);
    mission::removeCheckpoints(opt->out);  // a finished run has nothing to resume
    spdlog::info("explore: {} after {:.0f} s of flight, surface coverage {:.1f}%, {} rounds, "
                 "{} collisions; outputs in {}",
                 result.termination, result.flight_time_s, 100.0 * result.coverage.last().surface,
                 result.rounds, result.collisions.size(), opt->out);
    return result.collisions.empty() ? 0 : 3;
  };
}

}  // namespace nbv_cli
