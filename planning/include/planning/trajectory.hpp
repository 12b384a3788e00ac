#pragma once
#include <Eigen/Core>
#include <optional>

#include "planning/flight_limits.hpp"
#include "planning/path_planner.hpp"
#include "planning/route.hpp"

namespace planning {

// Time parametrisation: the vehicle flies each straight segment of a path from rest to rest
// with a trapezoidal speed profile (accelerate at amax, cruise at vmax, brake at amax; a
// triangle when the segment is short), so it never exceeds vmax or amax. Meanwhile the yaw
// turns the short way round at the yaw rate towards the heading that faces the next gap; if
// the turn is not done on arrival, the vehicle hovers until it is.

/// Time to fly `length` m from rest to rest, s.
double segmentFlightTime(double length, const FlightLimits& limits);
/// Distance covered `tau` s into such a flight of `length` m.
double segmentDistanceAt(double length, double tau, const FlightLimits& limits);

/// Flight time of one leg: along `path` while turning from yaw_from to yaw_to, s.
double legFlightTime(const Path& path, double yaw_from, double yaw_to, const FlightLimits& limits);

/// A route that starts at the vehicle (its first waypoint).
Route startRoute(const Eigen::Vector3d& position, double yaw);
/// Appends a leg: `path` starts at the route's last waypoint; the leg ends facing `yaw_to`,
/// and its last waypoint carries `nbv_rank`. Updates flight_time_s and length_m.
void appendLeg(Route& route, const Path& path, double yaw_to, std::optional<int> nbv_rank,
               const FlightLimits& limits);
/// Appends a turn in place at the route's end through `turn` rad (its sign is the direction;
/// more than a full turn is fine), at the yaw rate. A planar scanner sweeps its surroundings
/// so. Updates flight_time_s.
void appendTurnInPlace(Route& route, double turn, const FlightLimits& limits);
/// The same turn, swept while the route's last segment arrives where that segment has time to
/// spare beyond its own turn (the fan sweeps the goal's surroundings from the last metres of
/// the approach instead of from a hover); what does not fit is turned in place after.
/// Updates flight_time_s.
void appendSweepOnArrival(Route& route, double turn, const FlightLimits& limits);

/// The route re-timed with a turn in place through `turn` rad (appendTurnInPlace) after each
/// waypoint that carries an NBV rank, where the vehicle faces the gap: each leg after a turn
/// starts from the heading the turn ended at. The waypoints' positions and the NBV headings
/// are kept. This is the closed loop's view sweep for a route of many NBVs, flown in place
/// (a flight controller's mission can say a turn in place, not a sweep during an approach).
Route withTurnsAtViews(const Route& route, double turn, const FlightLimits& limits);

/// Where the vehicle is at time t along the route (the simulator's and the tests' view).
struct RouteState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};
RouteState sampleRoute(const Route& route, double t, const FlightLimits& limits);

}  // namespace planning
