#include "frontier_strategy.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "mapping/frontiers.hpp"
#include "planning/path_planner.hpp"
#include "planning/route_planner.hpp"
#include "planning/trajectory.hpp"
#include "stopwatch.hpp"

namespace mission {

FrontierStrategy::FrontierStrategy(FrontierStrategyParams params, planning::PlanningParams planning)
    : params_(std::move(params)), planning_(std::move(planning)) {}

StrategyPlan FrontierStrategy::plan(MapState& state, const VehicleState& vehicle) {
  StrategyPlan out;
  Stopwatch watch;
  std::vector<mapping::FrontierCluster> clusters =
      mapping::findFrontiers(state.map, state.box, params_.frontiers);
  out.compute_ms["frontiers"] = watch.lap();
  std::sort(clusters.begin(), clusters.end(), [&](const auto& a, const auto& b) {
    return (a.centroid - vehicle.position).squaredNorm() <
           (b.centroid - vehicle.position).squaredNorm();
  });

  const planning::PathPlanner planner(state.collision, planning_);
  const int tries = std::min<int>(params_.max_candidates, static_cast<int>(clusters.size()));
  for (int i = 0; i < tries && out.empty(); ++i) {
    const Eigen::Vector3d& centre = clusters[i].centroid;
    for (const Eigen::Vector3d& goal : planning::viewCandidates(
             planner, centre, centre, params_.goal_radius_m, params_.goal_candidates)) {
      const std::optional<planning::Path> path = planner.plan(vehicle.position, goal);
      if (!path) continue;
      const Eigen::Vector3d look = centre - goal;
      const double yaw = look.head<2>().norm() > 1e-6 ? std::atan2(look.y(), look.x()) : vehicle.yaw;
      out.route = planning::startRoute(vehicle.position, vehicle.yaw);
      planning::appendLeg(out.route, *path, yaw, std::nullopt, planning_.limits);
      out.best_gain = static_cast<double>(clusters[i].size());
      nbv::Viewpoint v;
      v.rank = 1;
      v.gain = out.best_gain;
      v.normalized_gain = 1.0;
      v.gap = centre.cast<float>();
      v.view_position = goal.cast<float>();
      v.yaw = static_cast<float>(yaw);
      out.viewpoints.push_back(v);
      break;
    }
  }
  out.compute_ms["paths"] = watch.lap();
  out.note = out.empty() ? (clusters.empty() ? "no frontier left" : "no frontier reachable")
                         : "frontier of " + std::to_string(clusters.size()) + " clusters";
  return out;
}

}  // namespace mission
