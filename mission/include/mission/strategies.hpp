#pragma once
// The exploration strategies of `nbv explore --planner`: the particle NBVs of the paper, FUEL,
// and the two classic baselines, all behind ExplorationStrategy.
#include <memory>
#include <string>

#include "mission/exploration_strategy.hpp"
#include "config/mission_config.hpp"

namespace mission {

/// The strategy named `planner` ("particle", "fuel", "frontier" or "nbvp"); std::invalid_argument
/// naming the valid ones otherwise. `config.planning` carries the box and vehicle limits.
std::unique_ptr<ExplorationStrategy> makeStrategy(const std::string& planner,
                                                  const config::MissionConfig& config,
                                                  const Eigen::AlignedBox3d& box);

}  // namespace mission
