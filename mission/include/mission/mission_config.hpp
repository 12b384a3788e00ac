#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>

#include "mission/config.hpp"
#include "mission/flight_export.hpp"
#include "planning/flight_limits.hpp"

/// The mission YAML (`nbv explore --config FILE`): one file with a section per module,
/// embedded defaults, every key documented (print them with defaultMissionConfigYaml()).
namespace mission {

/// The simulated scanner carried by the vehicle.
enum class SensorKind {
  Hokuyo2D,     ///< a planar scanner facing down under the vehicle, as in the paper
  Lidar3D,      ///< a spinning multi-beam LIDAR
  DepthCamera,  ///< a forward-looking depth camera
};

/// The closed loop's own parameters: when to stop, where to start.
struct MissionParams {
  double flight_time_budget_s = 900.0;  ///< battery: take-off to landing, s (15 min, the paper's)
  double reserve_s = 60.0;              ///< kept back beyond the flight home, s; < budget
  double takeoff_altitude_m = 5.0;      ///< first climb above home before the initial scan, m
  double coverage_target = 0.95;        ///< surface coverage that ends the mission, (0, 1]
  double min_gain_threshold = 10.0;     ///< ends when no NBV gains more, particles
  int max_rounds = 100;                 ///< NBV rounds before the mission ends
  SensorKind sensor = SensorKind::Hokuyo2D;
  std::uint64_t seed = 1;  ///< every random choice of the run derives from it
  Eigen::Vector3d home = Eigen::Vector3d::Zero();  ///< take-off and landing point, ENU m
};

/// Every module's parameters, as one mission YAML holds them.
struct MissionConfig {
  MissionParams mission;          ///< section `mission`
  planning::FlightLimits flight;  ///< section `planning.flight`
  ExportOptions flight_export;    ///< section `export` (`nbv plan`'s flight-controller files)
};

/// Registers a struct's fields into a section (one binder per parameter struct).
void bindConfig(ConfigSection& section, MissionParams& params);
void bindConfig(ConfigSection& section, planning::FlightLimits& limits);
void bindConfig(ConfigSection& section, ExportOptions& options);

/// The whole mission YAML's layout, bound to `config`.
ConfigSection missionConfigSection(MissionConfig& config);

/// The defaults overridden by `file` (see ConfigSection::loadFile for the errors).
MissionConfig loadMissionConfig(const std::filesystem::path& file);

/// Every key with its documentation, unit, range and default value, as loadable YAML.
std::string defaultMissionConfigYaml();

}  // namespace mission
