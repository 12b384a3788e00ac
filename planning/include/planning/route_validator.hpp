#pragma once
#include <optional>

#include "mapping/collision_model.hpp"
#include "planning/route.hpp"

namespace planning {

/// Re-checks a route after the map changed (the paper's outlook): the vehicle is at time t
/// along it; the rest must still be free. Milliseconds for a typical route.
class RouteValidator {
 public:
  /// Keeps a reference to `model` (call model.sync() after map updates).
  RouteValidator(const mapping::CollisionModel& model, double motion_resolution);

  struct Blocked {
    int segment = 0;  ///< waypoints[segment] → waypoints[segment + 1] is blocked
    double t = 0.0;   ///< the route time at which that segment starts, s
  };
  /// The first blocked segment of the route from time `t` on, or nullopt if all is free.
  /// The segment the vehicle is on is checked from where it is now (`position`).
  std::optional<Blocked> firstBlocked(const Route& route, double t,
                                      const Eigen::Vector3d& position) const;
  /// The whole route.
  std::optional<Blocked> firstBlocked(const Route& route) const;

 private:
  const mapping::CollisionModel& model_;
  double resolution_;
};

}  // namespace planning
