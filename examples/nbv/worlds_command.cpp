#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "config/mission_config.hpp"
#include "sim_world/catalog.hpp"
#include "sim_world/coverage.hpp"
#include "sim_world/observability.hpp"

namespace nbv_cli {

namespace {

struct WorldsOptions {
  bool observable = false;
  std::string world;
  std::uint64_t seed = 1;
  std::string config;
  int rays = 256;
  mission::WorldOptions world_options;
};

double degrees(double rad) { return rad * 180.0 / M_PI; }

/// The mission's vehicle and sensor as reach and sight. Elevations are upper bounds: a tilted
/// mount is taken to raise the field of view by its whole tilt.
sim_world::ObservabilityParams observabilityOf(const config::MissionConfig& c, int rays) {
  sim_world::ObservabilityParams p;
  p.clearance_m = c.vehicle.boundingRadius() + c.vehicle.safety_margin;
  p.voxel_size_m = std::min(p.voxel_size_m, p.clearance_m);  // a small vehicle needs finer cubes
  p.rays_per_sample = rays;
  switch (c.mission.sensor) {
    case config::SensorKind::Hokuyo2D:  // the fan's ends, turned in its plane by the roll
      p.max_range_m = c.hokuyo.max_range;
      p.max_elevation_deg = c.hokuyo.fov_deg / 2.0 - 90.0 + std::abs(degrees(c.hokuyo.mount.roll));
      break;
    case config::SensorKind::Lidar3D:
      p.max_range_m = c.lidar.max_range;
      p.max_elevation_deg = c.lidar.elevation_max_deg + std::abs(degrees(c.lidar.mount.pitch)) +
                            std::abs(degrees(c.lidar.mount.roll));
      break;
    case config::SensorKind::DepthCamera:
      p.max_range_m = c.camera.max_range;
      p.max_elevation_deg = c.camera.vfov_deg / 2.0 + std::abs(degrees(c.camera.mount.pitch));
      break;
  }
  p.max_elevation_deg = std::clamp(p.max_elevation_deg, -90.0, 90.0);
  return p;
}

/// One world's line: how much of its coverage samples the vehicle could ever see.
void printObservable(const std::string& name, const config::MissionConfig& config, int rays, bool has_config) {
  const auto began = std::chrono::steady_clock::now();
  const sim_world::World world = mission::loadMissionWorld(name, config);
  const sim_world::ObservabilityParams params = observabilityOf(config, rays);
  // Where the take-off climb ends, clear of the box top by a voxel more.
  const Eigen::Vector3d climb_top = mission::checkedStart(world, config).climb_top;
  const double top = world.box().max().z() - params.clearance_m - params.voxel_size_m;
  const Eigen::Vector3d start(climb_top.x(), climb_top.y(), std::min(climb_top.z(), top));
  const sim_world::Coverage coverage(world, config.coverage);
  std::vector<std::uint32_t> seen;
  try {
    seen = sim_world::observableSamples(world, coverage.samples(), start, params);
  } catch (const std::invalid_argument& e) {
    // An indoor world with the outdoor vehicle, say: name the world and the preset that fits it.
    const sim_world::WorldEntry* entry = sim_world::findWorld(name);
    const std::string hint = entry && !entry->preset.empty() && !has_config
                                 ? "; its benchmark flies --config " + entry->preset
                                 : "";
    throw std::invalid_argument(fmt::format("world '{}' with a vehicle of clearance {:.2f} m: {}{}", name,
                                            params.clearance_m, e.what(), hint));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  std::printf("%-12s seed %-3llu %8zu samples  %5.1f%% observable  (%.0f s)\n", world.name().c_str(),
              static_cast<unsigned long long>(config.mission.seed), coverage.samples().size(),
              100.0 * seen.size() / std::max<std::size_t>(1, coverage.samples().size()), seconds);
}

}  // namespace

Command addWorlds(CLI::App& app) {
  auto opt = std::make_shared<WorldsOptions>();
  app.add_flag("--observable", opt->observable,
               "for each world, the share of its ground-truth surface that the mission's sensor can see from "
               "anywhere the vehicle can fly: the ceiling of surface coverage");
  app.add_option("--world", opt->world, "only this embedded world or world file (with --observable)");
  CLI::Option* seed = app.add_option("--seed", opt->seed, "world seed (with --observable; overrides mission.seed)");
  app.add_option("--config", opt->config, "mission YAML: sensor, vehicle and coverage (with --observable)");
  app.add_option("--rays", opt->rays, "rays tried from each surface sample (with --observable)")
      ->check(CLI::Range(1, 1 << 16));
  addWorldOptions(app, opt->world_options);
  for (const char* needs : {"--world", "--seed", "--config", "--rays", "--up-axis", "--units", "--scale", "--box",
                            "--home", "--floor"})
    app.get_option(needs)->needs("--observable");
  return [opt, seed] {
    if (!opt->observable) {
      for (const auto& w : sim_world::catalog()) {
        const std::string preset = w.preset.empty() ? "" : " (" + w.preset + ")";
        std::printf("%-12s %s%s\n", w.name.c_str(), w.description.c_str(), preset.c_str());
      }
      return 0;
    }
    config::MissionConfig config = mission::loadRunConfig(opt->world, opt->config);
    mission::applyWorldOptions(opt->world_options, config.world);
    if (seed->count() > 0) config.mission.seed = opt->seed;
    if (!opt->world.empty()) {
      printObservable(opt->world, config, opt->rays, !opt->config.empty());
      return 0;
    }
    // Every world gets its line: one that does not fit this mission's vehicle is named, not the end.
    int failed = 0;
    for (const auto& w : sim_world::catalog()) {
      try {
        printObservable(w.name, config, opt->rays, !opt->config.empty());
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "nbv worlds: %s\n", e.what());
        ++failed;
      }
    }
    return failed == 0 ? 0 : 1;
  };
}

}  // namespace nbv_cli
