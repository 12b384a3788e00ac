#include "mission/mission_config.hpp"

#include <stdexcept>
#include <string>

#include "number_text.hpp"

namespace mission {

void bindConfig(ConfigSection& s, MissionParams& p) {
  s.add("flight_time_budget_s", p.flight_time_budget_s,
        "flight time the battery allows, take-off to landing", "s", Range::positive())
      .add("reserve_s", p.reserve_s, "flight time kept back beyond the flight home", "s",
           Range::nonNegative())
      .add("takeoff_altitude_m", p.takeoff_altitude_m,
           "height above home climbed to before the initial scan", "m", Range::positive())
      .add("coverage_target", p.coverage_target,
           "fraction of the ground-truth surface seen that ends the mission", "",
           Range::aboveUpTo(0.0, 1.0))
      .add("min_gain_threshold", p.min_gain_threshold,
           "the mission ends when no NBV gains more than this", "particles", Range::nonNegative())
      .add("max_rounds", p.max_rounds, "NBV rounds after which the mission ends", "",
           Range::atLeast(1))
      .addChoice("sensor", p.sensor,
                 {{"hokuyo2d", SensorKind::Hokuyo2D},
                  {"lidar3d", SensorKind::Lidar3D},
                  {"depth_camera", SensorKind::DepthCamera}},
                 "simulated scanner on the vehicle")
      .add("seed", p.seed, "seed of every random choice of the run")
      .add("home", p.home, "take-off and landing point, ENU", "m")
      .check([&p] {
        if (p.reserve_s >= p.flight_time_budget_s) {
          throw std::invalid_argument("reserve_s (" + detail::formatNumber(p.reserve_s) +
                                      ") must be less than flight_time_budget_s (" +
                                      detail::formatNumber(p.flight_time_budget_s) + ")");
        }
      });
}

void bindConfig(ConfigSection& s, planning::FlightLimits& l) {
  s.add("vmax", l.vmax, "maximum speed", "m/s", Range::positive())
      .add("amax", l.amax, "maximum acceleration", "m/s^2", Range::positive())
      .add("yaw_rate", l.yaw_rate, "maximum yaw rate", "rad/s", Range::positive());
}

void bindConfig(ConfigSection& s, ExportOptions& o) {
  s.addChoice(
       "altitude_frame", o.altitude_frame,
       {{"relative_to_home", AltitudeFrame::RelativeToHome}, {"absolute", AltitudeFrame::Absolute}},
       "altitudes of the exported positions: above home, or in the origin's datum (AMSL)")
      .addChoice("autopilot", o.autopilot,
                 {{"px4", Autopilot::PX4}, {"ardupilot", Autopilot::ArduPilot}},
                 "flight stack the mission is written for")
      .addChoice("end", o.end,
                 {{"return_to_launch", MissionEnd::ReturnToLaunch}, {"land", MissionEnd::Land}},
                 "what the vehicle does after the last waypoint")
      .add("acceptance_radius", o.acceptance_radius, "a waypoint counts as reached within it", "m",
           Range::positive())
      .add("nbv_hold_s", o.nbv_hold_s, "hover time at each NBV waypoint", "s", Range::nonNegative())
      .add("min_altitude_m", o.min_altitude_m, "lowest waypoint height above home allowed", "m")
      .add("max_altitude_m", o.max_altitude_m, "highest waypoint height above home allowed", "m")
      .check([&o] {
        if (!(o.min_altitude_m < o.max_altitude_m)) {
          throw std::invalid_argument("min_altitude_m (" + detail::formatNumber(o.min_altitude_m) +
                                      ") must be below max_altitude_m (" +
                                      detail::formatNumber(o.max_altitude_m) + ")");
        }
      });
}

ConfigSection missionConfigSection(MissionConfig& c) {
  ConfigSection root;
  bindConfig(root.section("mission", "the closed exploration loop: budget, stop rules, start"),
             c.mission);
  ConfigSection& planning = root.section("planning", "paths, timing and ordering of the NBVs");
  bindConfig(planning.section("flight", "the vehicle's kinematic limits"), c.flight);
  bindConfig(root.section("export", "flight-controller missions of `nbv plan`"), c.flight_export);
  // Each further module is one line here (its section) and one bindConfig overload above.
  return root;
}

MissionConfig loadMissionConfig(const std::filesystem::path& file) {
  MissionConfig config;
  missionConfigSection(config).loadFile(file);
  return config;
}

std::string defaultMissionConfigYaml() {
  MissionConfig defaults;
  return missionConfigSection(defaults).dump(
      "nbv mission configuration (nbv explore --config FILE).\n"
      "Every key is optional: the values below are the defaults. Units in brackets.");
}

}  // namespace mission
