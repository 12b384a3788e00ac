#include "mission/exploration_mission.hpp"

#include <stdexcept>
#include <utility>

#include "mission/exploration_run.hpp"
#include "mission/world_loading.hpp"

namespace mission {

ExplorationMission::ExplorationMission(config::MissionConfig config, sim_world::World world,
                                       std::string planner)
    : config_(config::withRunSeed(std::move(config))),
      world_(std::move(world)),
      planner_(std::move(planner)),
      map_(config_.map),
      cloud_(config_.map),
      start_(checkedStart(world_, config_)) {
  config_.planning.box_min = world_.box().min();
  config_.planning.box_max = world_.box().max();
}

void ExplorationMission::resumeFrom(MissionSnapshot snapshot, mapping::OccupancyMap map,
                                    const std::vector<Eigen::Vector3f>& cloud) {
  if (snapshot.result.trajectory.empty()) throw std::invalid_argument("a snapshot without a trajectory cannot be resumed");
  if (snapshot.result.sorties.empty() || !snapshot.result.sorties.back().flying())
    throw std::invalid_argument("a snapshot without a sortie in flight cannot be resumed");
  map_ = std::move(map);
  cloud_ = mapping::FusedCloud(config_.map);
  cloud_.insert(cloud);
  resume_ = std::move(snapshot);
}

MissionResult ExplorationMission::run(const MissionProgress& progress, const CheckpointSink& checkpoint) {
  ExplorationRun run(config_, planner_, world_, start_, map_, cloud_, progress);
  return run.run(resume_, checkpoint);
}

}  // namespace mission
