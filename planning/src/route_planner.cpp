#include "planning/route_planner.hpp"

#include <octomap/OcTree.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <map>
#include <memory>

#include "parallel/parallel_for.hpp"
#include "planning/cost_matrix.hpp"
#include "planning/tour_order.hpp"
#include "planning/trajectory.hpp"

namespace planning {

namespace {

using Clock = std::chrono::steady_clock;

/// The shortest leg time the first goal's gain rate is taken over, s: about what a stop and a
/// turn take, so that a goal beside the vehicle is not first for its nearness alone.
constexpr double kMinLegTimeS = 0.5;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// The vehicle's way to a goal: the view position it reaches and the path there (nullopt
/// when none of the `tried` positions was reached).
struct Reach {
  Eigen::Vector3d position;
  std::optional<Path> path;
  int tried = 0;
};

/// The view positions a goal's leg is searched from at once: its own and goal_alternatives.
std::size_t positionsPerGoal(const PlanningParams& params) {
  return 1 + std::size_t(std::max(0, params.goal_alternatives));
}

/// Plans the vehicle's path to `first`, the goal's view position; where it cannot be reached,
/// to up to goal_alternatives other positions near the NBV that see its gap, searched at the
/// same time as `first`. `seed` seeds the first query, the next ones seed + 1, ...
/// `call_off[i]` (one flag per position, positionsPerGoal) calls off position i's search.
Reach reachGoal(const PathPlanner& planner, const Eigen::Vector3d& vehicle, const nbv::Viewpoint& v,
                const Eigen::Vector3d& first, std::uint32_t seed, std::vector<std::atomic<bool>>& call_off) {
  const PlanningParams& params = planner.params();
  if (params.goal_alternatives <= 0 || planner.isMotionValid(vehicle, first)) {
    return {first, planner.plan(vehicle, first, seed, call_off[0]), 1};
  }
  std::vector<Eigen::Vector3d> positions = viewCandidates(planner, v.view_position.cast<double>(), v.gap.cast<double>(),
                                                          params.goal_search_radius_m, 2 + params.goal_alternatives);
  positions.erase(std::remove(positions.begin(), positions.end(), first), positions.end());
  positions.resize(std::min<std::size_t>(positions.size(), std::size_t(params.goal_alternatives)));
  positions.insert(positions.begin(), first);
  // Side by side: an unreachable position costs the whole time budget, so one after another
  // they cost it as many times. The first in order with a path wins; those after it are
  // called off, and those before it had none.
  std::vector<std::future<std::optional<Path>>> searches;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    searches.push_back(std::async(std::launch::async, [&, i] {
      return planner.plan(vehicle, positions[i], seed + std::uint32_t(i), call_off[i]);
    }));
  }
  Reach r{first, std::nullopt, 0};
  for (std::size_t i = 0; i < positions.size() && !r.path; ++i) {
    r.tried = int(i) + 1;
    if ((r.path = searches[i].get())) r.position = positions[i];
  }
  for (std::size_t j = std::size_t(r.tried); j < positions.size(); ++j) call_off[j] = true;
  return r;  // the searches called off end within an iteration, and their futures wait for them
}

/// reachGoal, with no one to call it off.
Reach reachGoal(const PathPlanner& planner, const Eigen::Vector3d& vehicle, const nbv::Viewpoint& v,
                const Eigen::Vector3d& first, std::uint32_t seed) {
  std::vector<std::atomic<bool>> call_off(positionsPerGoal(planner.params()));
  return reachGoal(planner, vehicle, v, first, seed, call_off);
}

std::string unreachable(const PlanningParams& params, int tried) {
  return "unreachable: no path from the vehicle within " + std::to_string(params.time_budget_s) + " s (" +
         std::to_string(tried) + " view positions tried)";
}

/// The heading at a goal: the NBV's own where its view position stands; re-aimed at the gap
/// where the position was moved.
double goalYaw(const nbv::Viewpoint& v, const Eigen::Vector3d& position) {
  return position == v.view_position.cast<double>() ? double(v.yaw)
                                                    : yawFacing(position, v.gap.cast<double>(), v.yaw);
}

/// The goals taking part in the order: node 0 is the vehicle, node i > 0 the NBV nbvs[index[i]]
/// at costs.positions[i].
struct Nodes {
  std::vector<int> index{-1};
  std::vector<int> alive;  ///< nodes still in the order
  CostMatrix costs;
};

/// The order over the alive nodes: best gain per second (dropping those not worth the detour
/// into `dropped`) or minimal flight time; first, where asked, the goal whose own leg pays best.
std::vector<int> orderNodes(const Nodes& nodes, const std::vector<nbv::Viewpoint>& nbvs,
                            const PlanningParams& params, std::vector<int>& dropped) {
  const std::vector<int>& alive = nodes.alive;
  const int m = int(alive.size());
  auto node = [&](int a) { return a ? alive[a - 1] : 0; };
  Eigen::MatrixXd time(m + 1, m + 1);
  std::vector<double> gains{0.0};
  for (int a = 0; a <= m; ++a) {
    for (int b = 0; b <= m; ++b) time(a, b) = nodes.costs.time(node(a), node(b));
    if (a) gains.push_back(nbvs[nodes.index[node(a)]].gain);
  }
  std::vector<int> sub_dropped;
  std::vector<int> order = params.gain_rate_drop_ratio > 0.0
              ? orderForGainRate(time, gains, params.gain_rate_drop_ratio, params.exact_order_max,
                                 params.order_restarts, params.seed, sub_dropped)
              : orderTour(time, params.exact_order_max, params.order_restarts, params.seed);
  if (params.first_goal_by_gain_rate) startAtBestGainRate(time, gains, kMinLegTimeS, order);
  for (int& a : order) a = node(a);
  for (int a : sub_dropped) dropped.push_back(node(a));
  return order;
}

/// The seed of the search for the vehicle's leg to nbvs[k].
std::uint32_t legSeed(const PlanningParams& params, int k) { return params.seed + std::uint32_t(97 * k); }

/// The vehicle's legs to goals, searched ahead of need. The first-leg loop below waits for one
/// goal's leg at a time; meanwhile the goals it is likeliest to ask for next are searched on
/// spare threads. A search depends only on its goal and seed, and is used only when the loop
/// asks for that goal, so the route is the same however many are searched ahead.
class VehicleLegs {
 public:
  VehicleLegs(const PathPlanner& planner, const Eigen::Vector3d& vehicle, const std::vector<nbv::Viewpoint>& nbvs)
      : planner_(planner), vehicle_(vehicle), nbvs_(nbvs) {
    const PlanningParams& p = planner.params();
    ahead_ = std::max(0, parallel::threadCount(p.threads) / int(positionsPerGoal(p)) - 1);
  }
  VehicleLegs(const VehicleLegs&) = delete;
  VehicleLegs& operator=(const VehicleLegs&) = delete;
  ~VehicleLegs() {  // the searches never asked for are called off; their futures wait for them
    for (auto& [node, s] : searches_) {
      for (std::atomic<bool>& f : s->call_off) f = true;
    }
  }

  /// How many goals are searched ahead of the one asked for (spare threads / search).
  int ahead() const { return ahead_; }

  /// Starts the search of node's leg to nbvs[k] at `position`, unless it has one.
  void start(int node, int k, const Eigen::Vector3d& position) {
    std::unique_ptr<Search>& s = searches_[node];
    if (s) return;
    s = std::make_unique<Search>(positionsPerGoal(planner_.params()));
    s->reach = std::async(std::launch::async, [this, k, position, flags = &s->call_off] {
      return reachGoal(planner_, vehicle_, nbvs_[k], position, legSeed(planner_.params(), k), *flags);
    });
  }

  /// The leg of `node` (see start), waiting for its search.
  Reach take(int node, int k, const Eigen::Vector3d& position) {
    start(node, k, position);
    const auto it = searches_.find(node);
    Reach r = it->second->reach.get();
    searches_.erase(it);
    return r;
  }

 private:
  struct Search {
    explicit Search(std::size_t positions) : call_off(positions) {}
    std::vector<std::atomic<bool>> call_off;  ///< one per view position tried
    std::future<Reach> reach;
  };
  const PathPlanner& planner_;
  const Eigen::Vector3d vehicle_;
  const std::vector<nbv::Viewpoint>& nbvs_;
  int ahead_ = 0;
  std::map<int, std::unique_ptr<Search>> searches_;
};

/// Starts the searches of the legs the first-leg loop is likeliest to ask for after the front
/// goal's (order[0]): those of the goals in `order` with the best gain per second of an
/// estimated vehicle leg.
void searchAhead(VehicleLegs& legs, const Nodes& nodes, const std::vector<nbv::Viewpoint>& nbvs,
                 const std::vector<int>& order) {
  if (legs.ahead() == 0) return;
  std::vector<std::pair<double, int>> next;  // (-gain per second, node)
  for (std::size_t i = 1; i < order.size(); ++i) {
    const int node = order[i];
    if (!nodes.costs.isEstimated(0, node)) continue;
    next.push_back({-nbvs[nodes.index[node]].gain / std::max(nodes.costs.time(0, node), kMinLegTimeS), node});
  }
  const std::size_t n = std::min(next.size(), std::size_t(legs.ahead()));
  std::partial_sort(next.begin(), next.begin() + std::ptrdiff_t(n), next.end());
  for (std::size_t i = 0; i < n; ++i) {
    const int node = next[i].second;
    legs.start(node, nodes.index[node], nodes.costs.positions[node]);
  }
}

/// With a horizon the legs from the vehicle start as estimates too (their straight lines).
/// The order's first leg is checked: where it is free, the order stands; where it is
/// blocked, it is planned, its time replaces the estimate and the order is made again, or
/// the goal leaves the order if it is unreachable, until the first leg is a planned one. Each
/// pass plans one leg or drops one goal, so only the goals the order picks are planned (the
/// legs searched ahead on spare threads are used only when picked).
std::vector<int> orderWithPlannedFirstLeg(const PathPlanner& planner, const Eigen::Vector3d& vehicle,
                                          const std::vector<nbv::Viewpoint>& nbvs, Nodes& nodes,
                                          RoutePlan& plan, std::vector<int>& rate_dropped) {
  const PlanningParams& params = planner.params();
  VehicleLegs legs(planner, vehicle, nbvs);
  for (;;) {
    rate_dropped.clear();
    std::vector<int> order = orderNodes(nodes, nbvs, params, rate_dropped);
    if (order.empty() || !nodes.costs.isEstimated(0, order.front())) return order;
    const int node = order.front(), k = nodes.index[node];
    CostMatrix& c = nodes.costs;
    if (planner.isMotionValid(vehicle, c.positions[node])) {  // the estimate was the leg: the order stands
      c.setLeg(0, node, {vehicle, c.positions[node]}, false, params.limits);
      return order;
    }
    legs.start(node, k, c.positions[node]);
    searchAhead(legs, nodes, nbvs, order);
    Reach r = legs.take(node, k, c.positions[node]);
    plan.path_queries += r.tried;
    if (!r.path) {
      plan.dropped.push_back({nbvs[k].rank, unreachable(params, r.tried), true});
      nodes.alive.erase(std::find(nodes.alive.begin(), nodes.alive.end(), node));
      continue;
    }
    if (r.position != c.positions[node]) {  // moved: its legs to the goals still in the order change too
      c.positions[node] = r.position;
      c.yaws[node] = goalYaw(nbvs[k], r.position);
      for (int other : nodes.alive) {
        if (other != node) c.setLeg(node, other, {c.positions[node], c.positions[other]}, true, params.limits);
      }
    }
    c.setLeg(0, node, std::move(*r.path), false, params.limits);
  }
}

}  // namespace

std::vector<Eigen::Vector3d> latticeOffsets(double radius, double step) {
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
  return offsets;
}

double yawFacing(const Eigen::Vector3d& from, const Eigen::Vector3d& target, double fallback) {
  const Eigen::Vector3d d = target - from;
  return d.head<2>().norm() > 1e-6 ? std::atan2(d.y(), d.x()) : fallback;
}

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
  for (const Eigen::Vector3d& o : latticeOffsets(radius, step)) {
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
  const bool horizon = params.flown_nbvs > 0;

  // 1. Goals, one NBV per task: the view position if it is free and sees the gap, else the
  // nearest such position within the search radius. Without a horizon the vehicle's path to
  // each is planned here too (with alternative positions where it cannot reach the first).
  auto t0 = Clock::now();
  std::vector<std::vector<Eigen::Vector3d>> first(nbvs.size());
  std::vector<Reach> reach(nbvs.size());
  parallel::parallelFor(nbvs.size(), params.threads, [&](std::size_t k) {
    const nbv::Viewpoint& v = nbvs[k];
    first[k] = viewCandidates(planner, v.view_position.cast<double>(), v.gap.cast<double>(),
                              params.goal_search_radius_m, 1);
    if (!horizon && !first[k].empty()) {
      reach[k] = reachGoal(planner, vehicle, v, first[k][0], legSeed(params, int(k)));
    }
  });
  plan.timings.goals_ms = msSince(t0);

  // 2. The legs between the vehicle and the goals.
  t0 = Clock::now();
  Nodes nodes;
  std::vector<Eigen::Vector3d> positions{vehicle};
  std::vector<double> yaws{vehicle_yaw};
  std::vector<Path> vehicle_paths{Path{}};
  for (std::size_t k = 0; k < nbvs.size(); ++k) {
    plan.path_queries += reach[k].tried;
    if (first[k].empty()) {
      plan.dropped.push_back({nbvs[k].rank, "no free position within " + std::to_string(params.goal_search_radius_m) +
                                                " m of the view position sees the gap"});
      continue;
    }
    if (!horizon && !reach[k].path) {
      plan.dropped.push_back({nbvs[k].rank, unreachable(params, reach[k].tried), true});
      continue;
    }
    const Eigen::Vector3d p = horizon ? first[k][0] : reach[k].position;
    nodes.index.push_back(int(k));
    nodes.alive.push_back(int(positions.size()));
    positions.push_back(p);
    yaws.push_back(goalYaw(nbvs[k], p));
    if (!horizon) vehicle_paths.push_back(std::move(*reach[k].path));
  }
  nodes.costs = computeCostMatrix(planner, positions, yaws, params.threads, horizon ? nullptr : &vehicle_paths);
  plan.path_queries += nodes.costs.path_queries;
  plan.timings.paths_ms = msSince(t0);

  // 3. Order.
  t0 = Clock::now();
  std::vector<int> rate_dropped;
  const std::vector<int> order = horizon ? orderWithPlannedFirstLeg(planner, vehicle, nbvs, nodes, plan, rate_dropped)
                                         : orderNodes(nodes, nbvs, params, rate_dropped);
  for (int d : rate_dropped) plan.dropped.push_back({nbvs[nodes.index[d]].rank, "gain per second: not worth the detour"});
  plan.timings.order_ms = msSince(t0);

  // 4. The timed route, up to the horizon; an estimated leg is planned now, and where it
  // cannot be the route ends before it.
  t0 = Clock::now();
  const CostMatrix& costs = nodes.costs;
  plan.route = startRoute(vehicle, vehicle_yaw);
  plan.ordered = int(order.size());
  int at = 0;
  for (int node : order) {
    if (horizon && int(plan.order.size()) == params.flown_nbvs) break;
    Path leg = costs.path(at, node);
    if (costs.isEstimated(at, node) && !planner.isMotionValid(costs.positions[at], costs.positions[node])) {
      ++plan.path_queries;
      std::optional<Path> planned =
          planner.plan(costs.positions[at], costs.positions[node], params.seed + std::uint32_t(node));
      if (!planned) break;
      leg = std::move(*planned);
    }
    const nbv::Viewpoint& v = nbvs[nodes.index[node]];
    appendLeg(plan.route, leg, costs.yaws[node], v.rank, params.limits);
    plan.order.push_back(v.rank);
    at = node;
  }
  plan.timings.trajectory_ms = msSince(t0);
  plan.timings.total_ms = msSince(t_start);
  spdlog::debug("planning: {} NBVs -> route of {} ({} dropped, {} path queries), {:.1f} s flight, {:.1f} ms",
                nbvs.size(), plan.order.size(), plan.dropped.size(), plan.path_queries, plan.route.flight_time_s,
                plan.timings.total_ms);
  return plan;
}

}  // namespace planning
