#pragma once
// What a closed-loop run records as it goes: the phase it is in, contacts with the ground
// truth, the result (summary.json is written from it) and the snapshot a checkpoint keeps.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "mission/coverage_log.hpp"
#include "nbv/viewpoint.hpp"
#include "planning/route.hpp"
#include "sim_world/trajectory.hpp"

namespace mission {

/// The phases of a mission; every transition is logged.
enum class MissionPhase { TakeOff, InitialScan, Plan, Fly, ReturnHome, Land, BatterySwap, Done };
const char* toString(MissionPhase phase);

/// A contact of the vehicle's sphere with the ground truth: when, where, in which part of
/// the flight, and whether the map said the position was free (a map that was wrong there)
/// or not (a flight leg that was not checked against the map).
struct Contact {
  double t = 0.0;  ///< s of mission time
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::string phase;      ///< what the vehicle was doing: "flying", "return home", ...
  bool map_free = false;  ///< the collision model called the position free
};

/// One battery's flight: take-off at home to touch-down there.
struct Sortie {
  double takeoff_t = 0.0;  ///< mission time of lift-off, s
  double landing_t = -1.0;  ///< mission time of touch-down, s; < 0 while it flies
  double surface_at_landing = 0.0;  ///< surface coverage when it touched down, [0, 1]
  std::string ended_by;  ///< why it landed: "flight-time budget" (a swap followed) or the termination
  bool flying() const { return landing_t < 0.0; }
};

/// What a closed-loop run did (summary.json is written from it).
struct MissionResult {
  std::string planner, world, backend;
  std::uint64_t seed = 0;
  CoverageLog coverage;
  double flight_time_s = 0.0;  ///< in the air, s: take-off to touch-down, summed over the sorties
  /// The batteries flown (mission.batteries at most), in order; between two, a battery swap
  /// of mission.battery_swap_s on the ground (time_s["battery swap"]).
  std::vector<Sortie> sorties;
  double path_length_m = 0.0;
  int rounds = 0;                   ///< planning rounds
  int replans = 0;                  ///< routes cut short because the map blocked them
  int replans_asked = 0;            ///< routes the strategy ended at an earlier waypoint to plan again
  /// Routes flown on into the next one without stopping (planning::FlightLimits::fly_through).
  int route_joins = 0;
  /// Mission time at which exploration ended (take-off included; the return home and landing
  /// not): what FUEL reports as its exploration time, s.
  double exploration_time_s = 0.0;
  int rounds_planned_ahead = 0;     ///< rounds computed while the route before them was flown
  int rounds_discarded = 0;         ///< of those, rounds not used: that route was cut short
  std::vector<Contact> collisions;  ///< contacts of the vehicle's sphere with the ground truth
  std::string termination;          ///< why exploration ended
  bool landed_home = false;
  /// Where mission time went, s: flying routes, hovering for rounds ("waiting for rounds"), the
  /// phases take-off, initial scan, return and landing, and on the ground "battery swap".
  std::map<std::string, double> time_s;
  std::map<std::string, double> compute_ms;  ///< wall time by stage, summed over rounds
  /// Map upkeep after each batch of scans, wall ms by part summed over the flight: "map"
  /// (scan insertion and cloud), "collision" (the collision model), "frontiers" (the frontier
  /// tracker, kept only for a strategy that reads it), "way home" (the path home measured far
  /// from home, loop.way_home_check_m). Not charged to mission time: like the
  /// sensor pipeline of a real vehicle (and FUEL's frontier update on each map update) it runs
  /// beside the planner, not in a round.
  std::map<std::string, double> upkeep_ms;
  std::vector<double> round_ms;  ///< wall time of each round
  /// At each round's start: its mission time, s, and the map's OcTree nodes (O(1) to read): the
  /// round time against map size (summary.json's "rounds_trace").
  std::vector<double> round_t;
  std::vector<std::size_t> round_map_nodes;
  /// What the map holds at the end: the OcTree's bytes and leaves, the fused cloud's points;
  /// and the process's peak resident memory (world, ground truth, map, planner together).
  struct Memory {
    std::size_t map_bytes = 0, map_leaves = 0, cloud_points = 0, peak_rss_bytes = 0;
  } memory;
  /// Rounds by what their route flew to (StrategyPlan::goal; "none": no route).
  std::map<std::string, int> rounds_by_goal;
  std::vector<sim_world::Pose> trajectory;  ///< flown (true) poses
  std::vector<nbv::Viewpoint> last_viewpoints;
  planning::Route last_route;
};

/// Progress on the way: the result so far, at every coverage sample.
using MissionProgress = std::function<void(const MissionResult& so_far)>;

/// Where a run stands at the top of an exploration round, the vehicle hovering: with the map
/// and the cloud, what it needs to go on from there (mission/checkpoint.hpp keeps it).
struct MissionSnapshot {
  MissionResult result;                ///< so far; the trajectory's last pose is the vehicle's
  std::vector<std::uint32_t> covered;  ///< coverage samples observed (Coverage::coveredSamples)
  int empty_rounds = 0;                ///< rounds in a row with nowhere to go
};

/// Called with a snapshot every loop.checkpoint_interval_s of mission time.
using CheckpointSink = std::function<void(const MissionSnapshot& snapshot)>;

}  // namespace mission
