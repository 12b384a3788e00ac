#include "frontier_strategy.hpp"

#include <algorithm>
#include <chrono>

#include "planning/path_planner.hpp"
#include "planning/route_planner.hpp"
#include "planning/trajectory.hpp"
#include "stopwatch.hpp"

namespace mission {

FrontierStrategy::FrontierStrategy(config::FrontierStrategyParams params, planning::PlanningParams planning)
    : params_(std::move(params)), planning_(std::move(planning)) {}

std::vector<Eigen::Vector3d> FrontierStrategy::spreadGoals(MapState& state, const Eigen::Vector3d& vehicle,
                                                           int count, double spacing_m,
                                                           std::vector<mapping::FrontierTracker::Ball> passed_over) const {
  passed_over.push_back({vehicle, params_.min_goal_distance_m});
  std::vector<Eigen::Vector3d> goals = state.frontiers.spreadCells(state.map, spacing_m, passed_over);
  const auto nearer = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return (a - vehicle).squaredNorm() < (b - vehicle).squaredNorm();
  };
  const std::size_t n = std::min(goals.size(), static_cast<std::size_t>(std::max(count, 0)));
  std::partial_sort(goals.begin(), goals.begin() + static_cast<std::ptrdiff_t>(n), goals.end(), nearer);
  goals.resize(n);
  return goals;
}

void FrontierStrategy::forgetLatestPlan() { flown_to_.resize(flown_to_before_plan_); }

bool FrontierStrategy::visitedEnough(const Eigen::Vector3d& cell) const {
  if (params_.max_visits <= 0) return false;
  const double r2 = params_.goal_radius_m * params_.goal_radius_m;
  const auto near = [&](const Eigen::Vector3d& v) { return (v - cell).squaredNorm() < r2; };
  return std::count_if(flown_to_.begin(), flown_to_.end(), near) >= params_.max_visits;
}

StrategyPlan FrontierStrategy::plan(MapState& state, const VehicleState& vehicle) {
  StrategyPlan out;
  flown_to_before_plan_ = flown_to_.size();
  Stopwatch watch;
  const std::vector<mapping::FrontierCluster> clusters = state.frontiers.clusters(state.map);
  out.compute_ms["frontiers"] = watch.lap();

  // Yamauchi: the nearest frontier the vehicle can reach. Clusters of a growing map are large
  // and their centroids meaningless, so goals are frontier cells, nearest first, at least
  // min_goal_distance away (closer ones are what the sensor already sees) and spread apart.
  struct Candidate {
    Eigen::Vector3d cell;
    double distance;
    std::size_t cluster;
  };
  std::vector<Candidate> cells;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    for (const Eigen::Vector3d& cell : clusters[c].cells) {
      const double d = (cell - vehicle.position).norm();
      if (d >= params_.min_goal_distance_m) cells.push_back({cell, d, c});
    }
  }
  // Nearest first from a heap: a growing map has hundreds of thousands of frontier cells and
  // only the first few are tried, so sorting them all would cost more than the rest.
  const auto farther = [](const Candidate& a, const Candidate& b) { return a.distance > b.distance; };
  std::make_heap(cells.begin(), cells.end(), farther);

  const planning::PathPlanner planner(state.collision, planning_);
  std::vector<Eigen::Vector3d> tried;
  for (auto heap_end = cells.end(); heap_end != cells.begin(); --heap_end) {
    if (static_cast<int>(tried.size()) >= params_.max_candidates || !out.empty()) break;
    std::pop_heap(cells.begin(), heap_end, farther);
    const Candidate& c = *(heap_end - 1);
    const bool near_tried = std::any_of(tried.begin(), tried.end(), [&](const Eigen::Vector3d& t) {
      return (t - c.cell).norm() < params_.goal_radius_m;
    });
    if (near_tried || visitedEnough(c.cell)) continue;
    tried.push_back(c.cell);
    for (const Eigen::Vector3d& goal : planning::viewCandidates(
             planner, c.cell, c.cell, params_.goal_radius_m, params_.goal_candidates)) {
      // A view position where the vehicle already is shows nothing new.
      if ((goal - vehicle.position).norm() < params_.min_goal_distance_m / 2) continue;
      const std::optional<planning::Path> path = planner.plan(vehicle.position, goal);
      if (!path) continue;
      const double yaw = planning::yawFacing(goal, c.cell, vehicle.yaw);
      out.route = planning::startRoute(vehicle.position, vehicle.yaw);
      planning::appendLeg(out.route, *path, yaw, std::nullopt, planning_.limits);
      out.best_gain = static_cast<double>(clusters[c.cluster].size());
      nbv::Viewpoint v;
      v.rank = 1;
      v.gain = out.best_gain;
      v.normalized_gain = 1.0;
      v.gap = c.cell.cast<float>();
      v.view_position = goal.cast<float>();
      v.yaw = static_cast<float>(yaw);
      out.viewpoints.push_back(v);
      flown_to_.push_back(c.cell);
      break;
    }
  }
  out.compute_ms["paths"] = watch.lap();
  if (!out.empty()) out.goal = "frontier";
  out.note = out.empty() ? (cells.empty()   ? "no frontier left"
                           : tried.empty() ? "every frontier cell lies near cells flown to before"
                                           : "no frontier reachable")
                         : "frontier cell " + std::to_string(tried.size()) + " of " +
                               std::to_string(cells.size()) + " in " +
                               std::to_string(clusters.size()) + " clusters";
  return out;
}

}  // namespace mission
