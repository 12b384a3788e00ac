#include "planning/route_planner.hpp"

#include <octomap/OcTree.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "parallel.hpp"
#include "planning/cost_matrix.hpp"
#include "planning/tour_order.hpp"
#include "planning/trajectory.hpp"

namespace planning {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double yawFacing(const Eigen::Vector3d& from, const Eigen::Vector3d& gap, double fallback) {
  const Eigen::Vector3d d = gap - from;
  return d.head<2>().norm() > 1e-6 ? std::atan2(d.y(), d.x()) : fallback;
}

/// Where to fly for one NBV: the reached position first (or all tried when none was reached).
struct Goal {
  const nbv::Viewpoint* nbv;
  std::vector<Eigen::Vector3d> candidates;
};

}  // namespace

bool seesGap(const mapping::OccupancyMap& map, const Eigen::Vector3d& from, const Eigen::Vector3d& gap) {
  const double res = map.resolution();
  const Eigen::Vector3d d = gap - from;
  const double len = d.norm();
  if (len <= res) return true;
  // Stop a cell short: the gap lies on the surface that was scanned.
  const Eigen::Vector3d end = from + d * ((len - res) / len);
  octomap::KeyRay ray;
  const octomap::OcTree& tree = map.tree();
  if (!tree.computeRayKeys(octomap::point3d(float(from.x()), float(from.y()), float(from.z())),
                           octomap::point3d(float(end.x()), float(end.y()), float(end.z())), ray)) {
    return false;
  }
  for (const octomap::OcTreeKey& k : ray) {
    const octomap::OcTreeNode* node = tree.search(k);
    if (node != nullptr && tree.isNodeOccupied(node)) return false;
  }
  return true;
}

std::vector<Eigen::Vector3d> viewCandidates(const PathPlanner& planner, const Eigen::Vector3d& view,
                                            const Eigen::Vector3d& gap, double radius,
                                            int max_count) {
  std::vector<Eigen::Vector3d> out;
  const auto& map = planner.model().map();
  auto accept = [&](const Eigen::Vector3d& p) {
    if (planner.isValid(p) && seesGap(map, p, gap)) out.push_back(p);
    return int(out.size()) >= max_count;
  };
  if (accept(view) || radius <= 0.0) return out;
  // A lattice no finer than a map cell and at most ~5 steps per radius, nearest first.
  const double step = std::max(planner.model().resolution(), radius / 5.0);
  const int r = int(std::floor(radius / step));
  std::vector<Eigen::Vector3d> offsets;
  for (int i = -r; i <= r; ++i) {
    for (int j = -r; j <= r; ++j) {
      for (int k = -r; k <= r; ++k) {
        const Eigen::Vector3d o = step * Eigen::Vector3d(i, j, k);
        if ((i || j || k) && o.norm() <= radius) offsets.push_back(o);
      }
    }
  }
  std::stable_sort(offsets.begin(), offsets.end(),
                   [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.norm() < b.norm(); });
  for (const Eigen::Vector3d& o : offsets) {
    if (accept(view + o)) break;
  }
  return out;
}

RoutePlan planRoute(const mapping::CollisionModel& model, const Eigen::Vector3d& vehicle,
                    double vehicle_yaw, const std::vector<nbv::Viewpoint>& nbvs,
                    const PlanningParams& params) {
  const auto t_start = Clock::now();
  const PathPlanner planner(model, params);
  RoutePlan plan;
  if (!planner.isValid(vehicle)) {
    // Reuse the planner's message: it says whether it is outside the box or in collision.
    planner.plan(vehicle, vehicle);
  }

  // 1+2. Goals and their paths from the vehicle, one NBV per task: the view position if it is
  // free and sees the gap, else the nearest such position within the search radius; further
  // candidates are searched only when the vehicle cannot reach the first.
  auto t0 = Clock::now();
  std::vector<Goal> goals(nbvs.size());
  std::vector<std::optional<Path>> reach(nbvs.size());
  detail::parallelFor(nbvs.size(), params.threads, [&](std::size_t k) {
    const nbv::Viewpoint& v = nbvs[k];
    const Eigen::Vector3d view = v.view_position.cast<double>(), gap = v.gap.cast<double>();
    Goal& g = goals[k];
    g.nbv = &v;
    g.candidates = viewCandidates(planner, view, gap, params.goal_search_radius_m, 1);
    for (std::size_t c = 0; c < g.candidates.size(); ++c) {
      reach[k] = planner.plan(vehicle, g.candidates[c], params.seed + std::uint32_t(97 * k + c));
      if (reach[k]) {
        g.candidates = {g.candidates[c]};
        break;
      }
      if (c == 0 && params.goal_alternatives > 0) {
        const Eigen::Vector3d first = g.candidates[0];
        std::vector<Eigen::Vector3d> more =
            viewCandidates(planner, view, gap, params.goal_search_radius_m, 2 + params.goal_alternatives);
        more.erase(std::remove(more.begin(), more.end(), first), more.end());
        more.resize(std::min<std::size_t>(more.size(), std::size_t(params.goal_alternatives)));
        g.candidates.insert(g.candidates.end(), more.begin(), more.end());
      }
    }
  });
  plan.timings.goals_ms = msSince(t0);
  t0 = Clock::now();
  std::vector<Eigen::Vector3d> positions{vehicle};
  std::vector<double> yaws{vehicle_yaw};
  std::vector<const nbv::Viewpoint*> node_nbv{nullptr};
  std::vector<Path> vehicle_paths{Path{}};
  for (std::size_t k = 0; k < goals.size(); ++k) {
    const Goal& g = goals[k];
    if (g.candidates.empty()) {
      plan.dropped.push_back({g.nbv->rank, "no free position within " +
                                               std::to_string(params.goal_search_radius_m) +
                                               " m of the view position sees the gap"});
      continue;
    }
    if (!reach[k]) {
      plan.dropped.push_back({g.nbv->rank, "unreachable: no path from the vehicle within " +
                                               std::to_string(params.time_budget_s) + " s (" +
                                               std::to_string(g.candidates.size()) +
                                               " view positions tried)"});
      continue;
    }
    const Eigen::Vector3d& p = g.candidates.front();
    positions.push_back(p);
    // The NBV's own heading where its view position stands; re-aimed at the gap where moved.
    yaws.push_back(p == g.nbv->view_position.cast<double>()
                       ? double(g.nbv->yaw)
                       : yawFacing(p, g.nbv->gap.cast<double>(), g.nbv->yaw));
    node_nbv.push_back(g.nbv);
    vehicle_paths.push_back(std::move(*reach[k]));
  }
  const CostMatrix costs = computeCostMatrix(planner, positions, yaws, params.threads, &vehicle_paths);
  plan.timings.paths_ms = msSince(t0);

  // 3. Order.
  t0 = Clock::now();
  std::vector<int> order;
  if (params.gain_rate_drop_ratio > 0.0) {
    std::vector<double> gains{0.0};
    for (std::size_t i = 1; i < node_nbv.size(); ++i) gains.push_back(node_nbv[i]->gain);
    std::vector<int> dropped;
    order = orderForGainRate(costs.time, gains, params.gain_rate_drop_ratio, params.exact_order_max,
                             params.order_restarts, params.seed, dropped);
    for (int d : dropped) plan.dropped.push_back({node_nbv[d]->rank, "gain per second: not worth the detour"});
  } else {
    order = orderTour(costs.time, params.exact_order_max, params.order_restarts, params.seed);
  }
  plan.timings.order_ms = msSince(t0);

  // 4. The timed route, up to the horizon; an estimated leg is planned now, and where it
  // cannot be the route ends before it.
  t0 = Clock::now();
  plan.route = startRoute(vehicle, vehicle_yaw);
  plan.ordered = int(order.size());
  int at = 0;
  for (int node : order) {
    if (params.flown_nbvs > 0 && int(plan.order.size()) == params.flown_nbvs) break;
    Path leg = costs.path(at, node);
    if (costs.isEstimated(at, node)) {
      std::optional<Path> planned = planner.plan(positions[at], positions[node], params.seed + std::uint32_t(node));
      if (!planned) break;
      leg = std::move(*planned);
    }
    appendLeg(plan.route, leg, yaws[node], node_nbv[node]->rank, params.limits);
    plan.order.push_back(node_nbv[node]->rank);
    at = node;
  }
  plan.timings.trajectory_ms = msSince(t0);
  plan.timings.total_ms = msSince(t_start);
  spdlog::debug("planning: {} NBVs -> route of {} ({} dropped), {:.1f} s flight, {:.1f} ms", nbvs.size(),
                plan.order.size(), plan.dropped.size(), plan.route.flight_time_s, plan.timings.total_ms);
  return plan;
}

}  // namespace planning
