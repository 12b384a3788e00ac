#pragma once
#include <optional>
#include <vector>

#include "mapping/frontiers.hpp"
#include "mission/strategies.hpp"

namespace mission {

/// Yamauchi: the nearest reachable frontier cluster (see FrontierStrategyParams).
class FrontierStrategy : public ExplorationStrategy {
 public:
  FrontierStrategy(FrontierStrategyParams params, planning::PlanningParams planning);
  std::string name() const override { return "frontier"; }
  StrategyPlan plan(MapState& state, const VehicleState& vehicle) override;
  /// Takes in the map's changes without planning: a strategy that falls back to this one
  /// rarely calls it every round, so that the fallback's round costs its clusters, not a
  /// rasterisation of the whole box once the map's change log no longer reaches back.
  void trackFrontiers(const MapState& state);
  /// Frontier cells spread over the map, for a strategy that weighs them beside its own
  /// goals: in each cube of spacing_m, the frontier cell nearest the cube's centre; the cubes
  /// nearest the vehicle first, up to `count`, none within min_goal_distance of it. Takes in
  /// the map's changes as trackFrontiers does.
  std::vector<Eigen::Vector3d> spreadGoals(const MapState& state, const Eigen::Vector3d& vehicle, int count,
                                           double spacing_m);

 private:
  /// The tracker of the mission's box, made at the first call.
  mapping::FrontierTracker& tracker(const MapState& state);

  FrontierStrategyParams params_;
  planning::PlanningParams planning_;
  std::optional<mapping::FrontierTracker> frontiers_;  ///< made at the first round, kept up to date
};

}  // namespace mission
