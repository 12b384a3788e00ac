#pragma once
#include <vector>

#include "mission/strategies.hpp"

namespace mission {

/// Yamauchi: the nearest reachable frontier cluster (see FrontierStrategyParams).
class FrontierStrategy : public ExplorationStrategy {
 public:
  FrontierStrategy(FrontierStrategyParams params, planning::PlanningParams planning);
  std::string name() const override { return "frontier"; }
  StrategyPlan plan(MapState& state, const VehicleState& vehicle) override;
  /// Frontier cells spread over the map, for a strategy that weighs them beside its own
  /// goals: in each cube of spacing_m, the frontier cell nearest the cube's centre; the cubes
  /// nearest the vehicle first, up to `count`, none within min_goal_distance of it.
  std::vector<Eigen::Vector3d> spreadGoals(MapState& state, const Eigen::Vector3d& vehicle, int count,
                                           double spacing_m) const;

 private:
  FrontierStrategyParams params_;
  planning::PlanningParams planning_;
};

}  // namespace mission
