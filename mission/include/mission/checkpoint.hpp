#pragma once
// Checkpoints of `nbv explore`, so that a run killed mid-flight goes on with `--resume DIR`.
// DIR/checkpoint/ holds config.yaml, run.json (world, planner) and, per checkpoint N,
// state-N.json, map-N.bt and cloud-N.pcd; `latest` names N and is written last, each file
// atomically, so a kill at any moment leaves the previous checkpoint whole.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "mapping/occupancy_map.hpp"
#include "mission/exploration_mission.hpp"
#include "config/mission_config.hpp"

namespace mission {

/// How the run was started: what --resume needs besides the configuration.
struct RunIdentity {
  std::string world;    ///< the --world argument (an embedded name or a file)
  std::string planner;
};

/// Writes checkpoint N = snapshot.result.rounds of `mission` into dir/checkpoint and drops
/// the one before. Throws std::runtime_error naming a file that cannot be written.
void saveCheckpoint(const std::filesystem::path& dir, const RunIdentity& run, const MissionSnapshot& snapshot,
                    const ExplorationMission& mission);

/// Removes the temporary files that writes killed half-way left in dir and dir/checkpoint
/// (names with ".tmp" and a process id); the files they were to replace are whole.
void removeInterruptedWrites(const std::filesystem::path& dir);

/// Removes dir/checkpoint (a finished run).
void removeCheckpoints(const std::filesystem::path& dir);

struct LoadedCheckpoint {
  RunIdentity run;
  config::MissionConfig config;
  MissionSnapshot snapshot;
  mapping::OccupancyMap map;
  std::vector<Eigen::Vector3f> cloud;
};

/// The latest checkpoint in dir/checkpoint. Throws std::runtime_error naming the file that
/// is missing or malformed (a folder that never had one says so).
LoadedCheckpoint loadCheckpoint(const std::filesystem::path& dir);

}  // namespace mission
