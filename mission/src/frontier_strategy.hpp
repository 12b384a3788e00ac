#pragma once
#include <optional>

#include "mapping/frontiers.hpp"
#include "mission/strategies.hpp"

namespace mission {

/// Yamauchi: the nearest reachable frontier cluster (see FrontierStrategyParams).
class FrontierStrategy : public ExplorationStrategy {
 public:
  FrontierStrategy(FrontierStrategyParams params, planning::PlanningParams planning);
  std::string name() const override { return "frontier"; }
  StrategyPlan plan(MapState& state, const VehicleState& vehicle) override;

 private:
  FrontierStrategyParams params_;
  planning::PlanningParams planning_;
  std::optional<mapping::FrontierTracker> frontiers_;  ///< made at the first round, kept up to date
};

}  // namespace mission
