#pragma once
#include <Eigen/Core>
#include <optional>
#include <vector>

namespace planning {

/// A timed waypoint of a route (DESIGN.md, `route.json`).
struct Waypoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< ENU, m
  double yaw = 0.0;                                    ///< heading, rad
  double t = 0.0;                                      ///< arrival time from route start, s
  std::optional<int> nbv_rank;                         ///< rank of the NBV seen from here, if any
  /// Signed turn, rad, swept in the last |sweep| / yaw_rate seconds before arriving here, after
  /// the turn towards yaw - sweep (appendSweepOnArrival); 0 for an ordinary waypoint.
  double sweep = 0.0;
  /// Speed the vehicle passes here at, m/s (trajectory.hpp); 0: it stops here.
  double speed = 0.0;
};

/// The path vertices in flying order, the vehicle's position first.
struct Route {
  std::vector<Waypoint> waypoints;
  double flight_time_s = 0.0;
  double length_m = 0.0;
};

}  // namespace planning
