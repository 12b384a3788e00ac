#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "planning/flight_limits.hpp"

namespace planning {

/// Every parameter of the planning module (SI units). The mission YAML fills this struct.
struct PlanningParams {
  /// OMPL planner by name: "RRTConnect" (fast, stops at the first path, then simplified),
  /// "InformedRRTstar" or "BITstar" (asymptotically optimal: use the whole time budget).
  std::string planner = "RRTConnect";
  /// Wall-clock budget per path query, s (> 0).
  double time_budget_s = 0.05;
  /// Motion-check resolution, m; 0 = half the map resolution. Never coarser than half a cell.
  double motion_resolution_m = 0.0;
  /// Longest tree edge of RRTConnect / InformedRRT*, m (> 0). Short edges are cheap to check
  /// and rarely wasted in clutter; OMPL's default (a fifth of the box diagonal) is too long.
  double range_m = 4.0;
  /// Shortcut and reduce the planner's path (OMPL's PathSimplifier).
  bool simplify = true;
  /// A view position in collision is moved to the nearest free position within this radius
  /// that still sees the gap, m (>= 0; 0 = never move).
  double goal_search_radius_m = 2.0;
  /// How many alternative view positions to try when the vehicle cannot reach an NBV (>= 0).
  int goal_alternatives = 2;
  FlightLimits limits;
  /// Trade gain for time: an NBV whose gain per second of its detour is below this fraction
  /// of the route's mean gain per second is dropped (the worst first, re-ordering after each
  /// drop). 0 keeps every reachable NBV; 1 keeps only those that pay their way on average.
  double gain_rate_drop_ratio = 0.0;
  /// The route starts at the goal of highest gain per second of its own leg from the vehicle;
  /// the other goals keep the tour's order. With a receding horizon only the first goals are
  /// flown before the next plan, and the tour that is shortest overall may start with a leg
  /// that shows little (a near goal of small gain). Off for a tour flown whole (`nbv plan`).
  /// The mission sets it from particle.first_goal_by_gain_rate.
  bool first_goal_by_gain_rate = false;
  /// Tours of up to this many NBVs are ordered exactly (Held–Karp, 1..16); larger ones by
  /// nearest-neighbour construction + 2-opt + Or-opt.
  int exact_order_max = 12;
  /// Random restarts of the heuristic order (>= 0), on top of nearest neighbour.
  int order_restarts = 8;
  /// Screening (as FUEL does): a pair of goals whose straight leg is blocked is planned only if
  /// one is among the other's this many nearest goals by the flight-time lower bound; other
  /// blocked pairs fly through the vehicle's position (a dear detour the order avoids).
  /// 0 plans every pair.
  int screen_neighbours = 6;
  /// A receding horizon: the route ends at the tour's flown_nbvs-th NBV (the vehicle plans
  /// again from there). The tour is still ordered over every NBV, but a blocked leg (the
  /// vehicle's too) is costed at its straight-line flight time instead of being planned, and
  /// only the legs up to the horizon are planned: the first before the order is final, the
  /// others after. 0 = the whole tour is flown.
  /// The mission sets it from particle.route_nbvs.
  int flown_nbvs = 0;
  /// Threads for the goal search and the cost matrix, and with a horizon for the vehicle legs
  /// searched ahead of need (one goal per 1 + goal_alternatives threads beyond the first);
  /// 0 = all hardware threads. The results do not depend on it: every query has its own seed.
  int threads = 0;
  /// Seed of every random choice (OMPL samplers, simplifier, restarts): same seed, same route
  /// (for RRTConnect, which does not depend on the time budget unless it runs out).
  std::uint32_t seed = 1;
  /// The planning box (the mission's bounding box), m. The vehicle never leaves it.
  Eigen::Vector3d box_min = Eigen::Vector3d(-32.0, -32.0, 0.0);
  Eigen::Vector3d box_max = Eigen::Vector3d(32.0, 32.0, 64.0);

  /// Throws std::invalid_argument naming the first bad field. `map_resolution` bounds the
  /// motion-check resolution.
  void validate(double map_resolution) const;
  /// The motion-check resolution in use, m.
  double motionResolution(double map_resolution) const;
};

}  // namespace planning
