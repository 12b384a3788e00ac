#pragma once
#include <optional>
#include <string>
#include <vector>

#include "mapping/fused_cloud.hpp"
#include "mapping/occupancy_map.hpp"
#include "mission/mission_result.hpp"
#include "config/mission_config.hpp"
#include "sim_world/start.hpp"
#include "sim_world/world.hpp"

namespace mission {

/// The closed exploration loop in a simulated world: take off, scan, then repeat {fuse scans,
/// plan with the strategy, fly while scanning, re-validate the rest of the route when the map
/// changes, replan when it is blocked} until the coverage target, no gain, or the flight-time
/// budget (keeping the reserve to get home), then return home and land. Compute time of each
/// round is charged to mission time: the next round runs while the vehicle flies the end of
/// its route (loop.plan_ahead_factor), and the vehicle hovers for what is left of it, or for
/// all of it when there was no route to fly (the first round, after a cut-short route).
class ExplorationMission {
 public:
  /// Checks the start first (checkedStart): a home where the vehicle does not fit is moved, or
  /// the mission refused with std::invalid_argument naming it.
  ExplorationMission(config::MissionConfig config, sim_world::World world, std::string planner);
  MissionResult run(const MissionProgress& progress = {}, const CheckpointSink& checkpoint = {});

  /// Makes run() go on from a snapshot instead of taking off, with the map and the fused
  /// cloud as they were. The strategy starts afresh (particles are poured again) and the
  /// simulation's random draws are seeded anew from the seed and the round.
  void resumeFrom(MissionSnapshot snapshot, mapping::OccupancyMap map,
                  const std::vector<Eigen::Vector3f>& cloud);

  /// The vehicle's map and fused cloud after run() (map.bt, cloud.pcd).
  const mapping::OccupancyMap& map() const { return map_; }
  const mapping::FusedCloud& cloud() const { return cloud_; }
  const config::MissionConfig& config() const { return config_; }
  /// Where the vehicle takes off, as checked against the ground truth.
  const sim_world::Start& start() const { return start_; }

 private:
  config::MissionConfig config_;
  sim_world::World world_;
  std::string planner_;
  mapping::OccupancyMap map_;
  mapping::FusedCloud cloud_;
  std::optional<MissionSnapshot> resume_;
  sim_world::Start start_;
};

}  // namespace mission
