#pragma once

namespace planning {

/// The vehicle's kinematic limits (SI units). Defaults are those of FUEL's benchmarks.
struct FlightLimits {
  double vmax = 2.0;       ///< maximum speed, m/s
  double amax = 2.0;       ///< maximum acceleration, m/s^2
  double yaw_rate = 1.05;  ///< maximum yaw rate, rad/s (60 deg/s)
  /// Whether the vehicle flies through a route's corners at the speed they allow (true) or
  /// stops at every waypoint (false: the rest-to-rest model, trajectory.hpp). Off by default:
  /// outdoors, with the paper's scanner, fuel flies 1.18-1.46x slower through than rest to rest
  /// and no planner gains (docs/benchmarks.md); FUEL's setup (bench/explore_fuel.yaml) turns it
  /// on, where fuel gains 1.10x.
  bool fly_through = false;
  /// How far from a corner's vertex the arc that rounds it may pass, m (the junction
  /// deviation): the corner's speed limit. Within the vehicle's safety margin (0.1 m in the
  /// FUEL benchmark, 0.3 m by default), so a real vehicle rounding the corner keeps clear.
  double corner_deviation_m = 0.1;
};

/// Lower bound of the time to fly `length` metres while turning `yaw_change` radians:
/// the slower of translation at vmax and rotation at the yaw rate (FUEL's screening cost).
double flightTimeLowerBound(double length, double yaw_change, const FlightLimits& limits);

}  // namespace planning
