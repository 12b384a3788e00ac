#pragma once

namespace planning {

/// The vehicle's kinematic limits (SI units). Defaults are those of FUEL's benchmarks.
struct FlightLimits {
  double vmax = 2.0;       ///< maximum speed, m/s
  double amax = 2.0;       ///< maximum acceleration, m/s^2
  double yaw_rate = 1.05;  ///< maximum yaw rate, rad/s (60 deg/s)
};

/// Lower bound of the time to fly `length` metres while turning `yaw_change` radians:
/// the slower of translation at vmax and rotation at the yaw rate (FUEL's screening cost).
double flightTimeLowerBound(double length, double yaw_change, const FlightLimits& limits);

}  // namespace planning
