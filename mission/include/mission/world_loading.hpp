#pragma once
#include <filesystem>
#include <string>

#include "config/mission_config.hpp"
#include "sim_world/start.hpp"
#include "sim_world/world.hpp"

/// The world of a run: an embedded world by name, or a world file read with the settings of
/// the mission YAML's section `world`, which the file's sidecar and the command line give too.
/// Each later source wins over an earlier one: the defaults, the sidecar NAME.yaml beside the
/// file, the mission YAML, the command line.
namespace mission {

/// Whether `name` is one of sim_world::catalog()'s worlds ("" is: the default world).
bool isEmbeddedWorld(const std::string& name);

/// The sidecar's keys over `settings`, if `world_file` has one (sim_world::sidecarPath): the
/// keys of the mission YAML's section `world`, at the sidecar's top level. Returns whether it
/// had one. Throws std::invalid_argument naming the sidecar, the line and the key for a bad
/// one.
bool applySidecar(const std::filesystem::path& world_file, sim_world::WorldSettings& settings);

/// The configuration of a run in `world`: the defaults, the world file's sidecar (logged when
/// there is one), then the mission YAML `config_file` (none when empty).
config::MissionConfig loadRunConfig(const std::string& world, const std::string& config_file);

/// World settings from the command line; "" = not given. Each given one replaces its key of
/// the section `world`, checked as the YAML's key is (the message names the option).
struct WorldOptions {
  std::string up_axis;  ///< --up-axis: +x, -x, +y, -y, +z, -z (x, y, z for +)
  std::string units;    ///< --units: m, cm, mm
  std::string scale;    ///< --scale: > 0
  std::string box;      ///< --box xmin,ymin,zmin,xmax,ymax,zmax, m
  std::string home;     ///< --home x,y,z, m
  bool floor = false;   ///< --floor: add a ground slab
};
void applyWorldOptions(const WorldOptions& options, sim_world::WorldSettings& settings);

/// The world a run flies in: an embedded world by name (seeded by mission.seed; "" = the
/// default), else the world file, read with config.world. Throws std::invalid_argument for a
/// name that is neither, and for settings that only world files take (up_axis, units, scale,
/// the box, floor, cloud_voxel_m) given with an embedded world.
sim_world::World loadMissionWorld(const std::string& name_or_file, const config::MissionConfig& config);

/// The start a mission's vehicle and take-off must fit: its bounding radius and safety
/// margin, mission.takeoff_altitude_m, loop.free_bubble_radius_m, world.home_search_radius_m.
sim_world::StartParams startParams(const config::MissionConfig& config);

/// sim_world::freeStart at the world's home for the mission's vehicle, with a log line when
/// the home was moved; std::invalid_argument naming the home when no start within reach fits.
sim_world::Start checkedStart(const sim_world::World& world, const config::MissionConfig& config);

}  // namespace mission
