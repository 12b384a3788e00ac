#include "planning/route_validator.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace planning {

RouteValidator::RouteValidator(const mapping::CollisionModel& model, double motion_resolution)
    : model_(model), resolution_(motion_resolution) {
  if (!(motion_resolution > 0.0)) {
    throw std::invalid_argument("route validator motion_resolution must be > 0 m, got " +
                                std::to_string(motion_resolution));
  }
}

std::optional<RouteValidator::Blocked> RouteValidator::firstBlocked(const Route& route, double t,
                                                                    const Eigen::Vector3d& position) const {
  const auto& w = route.waypoints;
  // The segment under way: the last waypoint reached at or before t.
  const auto next = std::upper_bound(w.begin(), w.end(), t,
                                     [](double v, const Waypoint& p) { return v < p.t; });
  if (next == w.end()) return std::nullopt;
  for (auto it = next; it != w.end(); ++it) {
    const int seg = int(it - w.begin()) - 1;
    const Eigen::Vector3d& from = it == next ? position : (it - 1)->position;
    if (!model_.isSegmentFree(from, it->position, resolution_)) {
      return Blocked{std::max(seg, 0), seg >= 0 ? w[seg].t : 0.0};
    }
  }
  return std::nullopt;
}

std::optional<RouteValidator::Blocked> RouteValidator::firstBlocked(const Route& route) const {
  if (route.waypoints.empty()) return std::nullopt;
  return firstBlocked(route, route.waypoints.front().t, route.waypoints.front().position);
}

}  // namespace planning
