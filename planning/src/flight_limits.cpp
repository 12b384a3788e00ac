#include "planning/flight_limits.hpp"

#include <algorithm>
#include <cmath>

namespace planning {

double flightTimeLowerBound(double length, double yaw_change, const FlightLimits& limits) {
  // Yaw wraps: turning by more than pi the other way round is never needed.
  const double turn = std::abs(std::remainder(yaw_change, 2.0 * M_PI));
  return std::max(std::abs(length) / limits.vmax, turn / limits.yaw_rate);
}

}  // namespace planning
