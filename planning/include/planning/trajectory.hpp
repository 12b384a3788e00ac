#pragma once
#include <Eigen/Core>
#include <optional>

#include "planning/flight_limits.hpp"
#include "planning/path_planner.hpp"
#include "planning/route.hpp"

namespace planning {

// Time parametrisation. A route is a polyline that the vehicle flies along exactly (so its
// clearance is the one the path planner checked), each segment under vmax and amax, its speed
// changing at amax (kinematics::SpeedProfile), the yaw turning at no more than the yaw rate.
//
// Fly-through model (FlightLimits::fly_through, the default). Every waypoint gets a
// pass-through speed (Waypoint::speed), the standard forward/backward pass over the polyline:
//   v_0 = the vehicle's speed at the start (0 for a new route), v_n = 0 (every route ends at
//   rest at its last waypoint),
//   v_j <= c_j, the corner limit of waypoint j,
//   v_j <= sqrt(v_{j-1}^2 + 2 amax L_j)   (forward: reachable over the segment before),
//   v_j <= sqrt(v_{j+1}^2 + 2 amax L_{j+1}) (backward: it can still brake for the next),
// each v_j the largest that meets them all. The corner limit is the junction-deviation model:
// the corner, of interior angle theta between its two segments (pi = straight on), is taken
// as the arc tangent to both that passes within d = corner_deviation_m of the vertex, of
// radius r = d sin(theta/2) / (1 - sin(theta/2)), at the speed whose centripetal
// acceleration is amax: c_j = min(vmax, sqrt(amax r)). Straight on has no limit (r infinite),
// a reversal 0. The simulated vehicle still follows the polyline itself; the corner limit is
// the speed at which a real vehicle, given the same acceleration, could round the corner
// within d of the path that was checked, well inside the safety margin. A waypoint is a stop
// (c_j = 0) where the route turns in place (a segment of no length before or after it) or
// sweeps on arrival (Waypoint::sweep). Each segment is then flown in its fastest profile
// between its end speeds; where its turn at the yaw rate, |yaw_j - yaw_{j-1}| / yaw_rate,
// takes longer, the segment is slowed to last as long (its cruise speed lowered; where its
// ends are too fast for that, their limits are lowered until it can), so that the turn and
// the translation end together and the yaw rate is never exceeded. Along a leg the yaw turns
// at the yaw rate from the leg's start towards the heading that faces the next gap; if the
// turn is not done on arrival, the vehicle turns in place (a stop) until it is.
//
// Rest-to-rest model (fly_through false, the model before): every waypoint is a stop; each
// segment is a trapezoid (accelerate at amax, cruise at vmax, brake at amax; a triangle when
// the segment is short).
//
// A leg's time (legFlightTime, the tour costs) is that of the leg alone, from rest to rest:
// in a route of many legs an NBV that is not a stop is flown through, so the route's time is
// at most the sum of its legs' times.

/// Time to fly `length` m from rest to rest, s.
double segmentFlightTime(double length, const FlightLimits& limits);
/// Distance covered `tau` s into such a flight of `length` m.
double segmentDistanceAt(double length, double tau, const FlightLimits& limits);

/// The corner limit at a waypoint between segments along `in` and `out` (any length > 0), m/s.
double cornerSpeed(const Eigen::Vector3d& in, const Eigen::Vector3d& out, const FlightLimits& limits);

/// Re-times `route` by the fly-through model (whatever limits.fly_through says): the
/// pass-through speeds from its first waypoint, where the vehicle moves at `start_speed` along
/// the first segment, then the waypoints' times from the first one's. False, and the route
/// unchanged, when the vehicle cannot slow down in time for the route's stops, or cannot both
/// keep that start speed and turn at the yaw rate on the first segment.
bool timeRoute(Route& route, const FlightLimits& limits, double start_speed = 0.0);

/// Flight time of one leg from rest to rest: along `path` while turning from yaw_from to
/// yaw_to, s (the time appendLeg gives it).
double legFlightTime(const Path& path, double yaw_from, double yaw_to, const FlightLimits& limits);

/// A route that starts at the vehicle (its first waypoint).
Route startRoute(const Eigen::Vector3d& position, double yaw);
/// Appends a leg: `path` starts at the route's last waypoint; the leg ends facing `yaw_to`,
/// and its last waypoint carries `nbv_rank`. Updates flight_time_s and length_m; with
/// fly_through, the whole route is re-timed (the route's old end becomes a corner).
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

/// The rest of `route` flown on from `t` s into it, from where the vehicle then is with the
/// speed it then has (sampleRoute), as a route of its own that starts there at time t: the
/// waypoints still ahead up to waypoint `last`, then, if `next` is given (a route whose first
/// waypoint is waypoint `last`), on through `next`'s, waypoint `last` a corner between the two.
/// Its times count from there; re-timed by timeRoute. std::nullopt where timeRoute fails: the
/// vehicle cannot stop in time at what becomes the end (with `next` it can: it could stop at
/// waypoint `last` before), or cannot keep its speed and turn at the yaw rate.
std::optional<Route> continueRoute(const Route& route, double t, std::size_t last, const Route* next,
                                   const FlightLimits& limits);

}  // namespace planning
