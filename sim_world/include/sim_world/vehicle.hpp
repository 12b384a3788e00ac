#pragma once
#include <vector>

#include "sim_world/trajectory.hpp"

namespace sim_world {

/// The simulated vehicle's limits and localisation error (the mission YAML loads these).
struct VehicleParams {
  double vmax = 3.0;       ///< m/s, top speed
  double amax = 2.0;       ///< m/s^2, acceleration and braking
  double yaw_rate = 1.0;   ///< rad/s, top turn rate
  double sample_dt = 0.02; ///< s, spacing of the trajectory's knots
  double position_noise = 0.0;  ///< m, standard deviation of the localisation error per axis
  double yaw_noise = 0.0;       ///< rad, standard deviation of the heading error
  double noise_correlation_time = 10.0;  ///< s, the error drifts as a Gauss-Markov process
};

/// A point mass that flies a timed route: each leg is a straight line from the speed it starts
/// at (the last leg's end speed) to its waypoint's speed (kinematics::SpeedProfile: speed
/// changes at amax, a cruise under vmax), turning to the waypoint's yaw at the yaw rate from
/// the leg's start. A leg takes the time the route gives it when that is feasible (the vehicle
/// then cruises slower) and its shortest time otherwise (it then arrives late, and later legs
/// start late too). A waypoint of speed 0 is a stop; a route of stops only is flown rest to
/// rest, leg by leg (trapezoids), as before waypoints had speeds.
class Vehicle {
 public:
  explicit Vehicle(VehicleParams params = {});
  const VehicleParams& params() const { return params_; }

  /// The flight from `start` (at start.t) through `route` (waypoint t counts from start.t).
  /// With localisation noise, `seed` draws the error (zero at the start: the vehicle knows
  /// where it took off). `start_speed`: how fast the vehicle already moves towards the first
  /// waypoint, m/s. Throws std::invalid_argument for bad limits, non-finite input, or a speed
  /// it cannot keep to: above vmax, or one it cannot brake to within the leg.
  Trajectory fly(const Pose& start, const std::vector<TimedWaypoint>& route, unsigned seed = 0,
                 double start_speed = 0.0) const;

  /// Shortest time of one rest-to-rest leg of `distance` m turning by `yaw_change` rad.
  double legTime(double distance, double yaw_change) const;

 private:
  VehicleParams params_;
};

}  // namespace sim_world
