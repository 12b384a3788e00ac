#pragma once
#include <vector>

#include "mission/strategies.hpp"

namespace mission {

/// Yamauchi: the nearest reachable frontier cluster (see FrontierStrategyParams).
class FrontierStrategy : public ExplorationStrategy {
 public:
  FrontierStrategy(config::FrontierStrategyParams params, planning::PlanningParams planning);
  std::string name() const override { return "frontier"; }
  StrategyPlan plan(MapState& state, const VehicleState& vehicle) override;
  bool readsFrontiers() const override { return true; }
  double viewSweepDeg() const override { return params_.view_sweep_deg; }
  void forgetLatestPlan() override;
  /// Frontier cells spread over the map, for a strategy that weighs them beside its own
  /// goals: in each cube of spacing_m, the frontier cell nearest the cube's centre; the cubes
  /// nearest the vehicle first, up to `count`, none within min_goal_distance of it nor in a
  /// ball of `passed_over` (where the cube's next cell nearest its centre stands in).
  std::vector<Eigen::Vector3d> spreadGoals(MapState& state, const Eigen::Vector3d& vehicle, int count,
                                           double spacing_m,
                                           std::vector<mapping::FrontierTracker::Ball> passed_over = {}) const;

 private:
  /// True where `cell` lies within goal_radius_m of max_visits cells flown to before.
  bool visitedEnough(const Eigen::Vector3d& cell) const;

  config::FrontierStrategyParams params_;
  planning::PlanningParams planning_;
  std::vector<Eigen::Vector3d> flown_to_;  ///< the frontier cell of every route, in order
  std::size_t flown_to_before_plan_ = 0;
};

}  // namespace mission
