#pragma once
// The cluttered, scanned room the planning tests share (built once per test program).
#include "synthetic_world.hpp"
#include "planning/planning_params.hpp"

namespace planning_test {

#if defined(__SANITIZE_ADDRESS__)
constexpr int kRays = 6000;
#else
constexpr int kRays = 20000;
#endif

inline const synthetic::World& world() {
  static const synthetic::World w = synthetic::clutteredRoom({0, 0, 0}, {16, 16, 6}, 16, 11);
  return w;
}

inline const mapping::OccupancyMap& map() {
  static const mapping::OccupancyMap m =
      synthetic::scanWorld(world(), synthetic::scanOrigins(world(), 3, 3, 3.0), kRays, 0.25);
  return m;
}

inline mapping::VehicleShape vehicle() {
  mapping::VehicleShape s;
  s.size = {0.3, 0.3, 0.3};
  s.safety_margin = 0.1;
  return s;
}

inline planning::PlanningParams params() {
  planning::PlanningParams p;
  p.box_min = world().lo;
  p.box_max = world().hi;
  p.time_budget_s = 0.5;
  return p;
}

/// Distance from p to the nearest obstacle or wall of the analytic world (ground truth).
inline double clearance(const Eigen::Vector3d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (const synthetic::Box& b : world().allBoxes()) {
    d = std::min(d, (p.cwiseMax(b.lo).cwiseMin(b.hi) - p).norm());
  }
  return d;
}

}  // namespace planning_test
