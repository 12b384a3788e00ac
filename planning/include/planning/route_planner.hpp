#pragma once
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "mapping/collision_model.hpp"
#include "nbv/viewpoint.hpp"
#include "planning/path_planner.hpp"
#include "planning/planning_params.hpp"
#include "planning/route.hpp"

namespace planning {

/// An NBV the route leaves out, and why.
struct DroppedNbv {
  int rank = 0;
  std::string reason;
  bool unreachable = false;  ///< no path from the vehicle was found (not a matter of view or gain)
};

/// The outcome of planRoute.
struct RoutePlan {
  Route route;                     ///< timed waypoints, the vehicle's position first
  std::vector<int> order;          ///< NBV ranks in flying order (up to the horizon)
  int ordered = 0;                 ///< NBVs in the tour (beyond the horizon too)
  std::vector<DroppedNbv> dropped;
  int path_queries = 0;            ///< OMPL queries made (straight legs checked need none)
  /// goals: fixing the goals and planning their paths from the vehicle; paths: the paths
  /// between goals; order: the tour; trajectory: the time parametrisation.
  struct Timings {
    double goals_ms = 0, paths_ms = 0, order_ms = 0, trajectory_ms = 0, total_ms = 0;
  } timings;
};

/// The points of a cubic lattice of this step (m, > 0) within `radius` of the origin, the
/// origin left out, nearest first (ties in x, y, z order).
std::vector<Eigen::Vector3d> latticeOffsets(double radius, double step);

/// Candidate view positions for a gap, nearest to `view` first: in the box, free, and with a
/// line of sight to `gap` through no occupied cell; `view` itself first if it qualifies.
/// Searches a lattice within `radius`; at most `max_count` are returned.
std::vector<Eigen::Vector3d> viewCandidates(const PathPlanner& planner, const Eigen::Vector3d& view,
                                            const Eigen::Vector3d& gap, double radius,
                                            int max_count);

/// The heading from `from` toward `target`, rad; `fallback` where the target lies straight
/// above or below.
double yawFacing(const Eigen::Vector3d& from, const Eigen::Vector3d& target, double fallback);

/// True if no occupied cell lies on the segment from `from` to within one cell of `gap`.
bool seesGap(const mapping::OccupancyMap& map, const Eigen::Vector3d& from, const Eigen::Vector3d& gap);

/// The whole pipeline: NBVs → goals fixed (moved to the nearest free position within the
/// search radius that still sees the gap, or dropped with the reason) → paths between the
/// vehicle and all goals (parallel) → order (minimal flight time, or best gain per second)
/// → the timed route. With a horizon (params.flown_nbvs) the route ends at the tour's
/// flown_nbvs-th NBV, and blocked legs are costed at their straight-line flight time and
/// planned only where the route flies them: the vehicle's first leg before the order is final
/// (an unreachable goal leaves the order there), the later ones as the route is timed.
/// Throws std::invalid_argument if the vehicle is outside the box or in collision, or a
/// parameter is bad.
RoutePlan planRoute(const mapping::CollisionModel& model, const Eigen::Vector3d& vehicle,
                    double vehicle_yaw, const std::vector<nbv::Viewpoint>& nbvs,
                    const PlanningParams& params);

}  // namespace planning
