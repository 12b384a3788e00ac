#include "planning/trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace planning {

namespace {

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

struct ProfilePoint {
  double distance, speed;
};

/// The rest-to-rest trapezoid (or triangle) of `length` at time tau.
ProfilePoint profileAt(double length, double tau, const FlightLimits& lim) {
  const double total = segmentFlightTime(length, lim);
  tau = std::clamp(tau, 0.0, total);
  // Peak speed: vmax, or less when the segment is too short to reach it.
  const double peak = std::min(lim.vmax, std::sqrt(length * lim.amax));
  const double ta = peak / lim.amax;
  if (tau <= ta) return {0.5 * lim.amax * tau * tau, lim.amax * tau};
  if (tau >= total - ta) {
    const double r = total - tau;
    return {length - 0.5 * lim.amax * r * r, lim.amax * r};
  }
  return {0.5 * lim.amax * ta * ta + peak * (tau - ta), peak};
}

}  // namespace

double segmentFlightTime(double length, const FlightLimits& lim) {
  length = std::abs(length);
  if (length * lim.amax <= lim.vmax * lim.vmax) return 2.0 * std::sqrt(length / lim.amax);
  return length / lim.vmax + lim.vmax / lim.amax;
}

double segmentDistanceAt(double length, double tau, const FlightLimits& lim) {
  return profileAt(length, tau, lim).distance;
}

double legFlightTime(const Path& path, double yaw_from, double yaw_to, const FlightLimits& lim) {
  double t = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) t += segmentFlightTime((path[i] - path[i - 1]).norm(), lim);
  return std::max(t, std::abs(wrapAngle(yaw_to - yaw_from)) / lim.yaw_rate);
}

Route startRoute(const Eigen::Vector3d& position, double yaw) {
  Route r;
  r.waypoints.push_back({position, wrapAngle(yaw), 0.0, std::nullopt});
  return r;
}

void appendLeg(Route& route, const Path& path, double yaw_to, std::optional<int> nbv_rank,
               const FlightLimits& lim) {
  const Waypoint from = route.waypoints.back();
  const double turn = wrapAngle(yaw_to - from.yaw);
  const double turn_time = std::abs(turn) / lim.yaw_rate;
  // Heading after tau seconds of the leg: turning at the yaw rate until it faces the gap.
  auto yawAt = [&](double tau) {
    return wrapAngle(from.yaw + std::copysign(std::min(std::abs(turn), lim.yaw_rate * tau), turn));
  };
  double tau = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double len = (path[i] - path[i - 1]).norm();
    tau += segmentFlightTime(len, lim);
    route.length_m += len;
    route.waypoints.push_back({path[i], yawAt(tau), from.t + tau, std::nullopt});
  }
  if (path.size() < 2 || turn_time > tau) {
    // Still turning on arrival (or no motion at all): hover in place until facing the gap.
    route.waypoints.push_back({path.empty() ? from.position : path.back(), wrapAngle(yaw_to),
                               from.t + std::max(tau, turn_time), std::nullopt});
  }
  route.waypoints.back().nbv_rank = nbv_rank;
  route.flight_time_s = route.waypoints.back().t;
}

void appendTurnInPlace(Route& route, double turn, const FlightLimits& lim) {
  // In steps of at most a quarter turn, so that each step's short way round is `turn`'s way.
  const int steps = static_cast<int>(std::ceil(std::abs(turn) / (0.5 * M_PI)));
  const Eigen::Vector3d at = route.waypoints.back().position;
  for (int i = 0; i < steps; ++i) {
    appendLeg(route, {at}, route.waypoints.back().yaw + turn / steps, std::nullopt, lim);
  }
}

void appendSweepOnArrival(Route& route, double turn, const FlightLimits& lim) {
  auto& w = route.waypoints;
  if (w.size() >= 2 && w.back().position != w[w.size() - 2].position && w.back().sweep == 0.0) {
    Waypoint& arrival = w.back();
    const Waypoint& before = w[w.size() - 2];
    // A spare of rounding size is none: a sweep that short is no sweep.
    constexpr double kNoSpare = 1e-6;  // s
    const double spare = arrival.t - before.t - std::abs(wrapAngle(arrival.yaw - before.yaw)) / lim.yaw_rate;
    arrival.sweep = spare > kNoSpare ? std::copysign(std::min(std::abs(turn), spare * lim.yaw_rate), turn) : 0.0;
    arrival.yaw = wrapAngle(arrival.yaw + arrival.sweep);
    turn -= arrival.sweep;
  }
  constexpr double kNoTurn = 1e-9;  // rad
  if (std::abs(turn) > kNoTurn) appendTurnInPlace(route, turn, lim);
}

Route withTurnsAtViews(const Route& route, double turn, const FlightLimits& lim) {
  if (route.waypoints.empty()) return route;
  Route out = startRoute(route.waypoints.front().position, route.waypoints.front().yaw);
  Path leg{out.waypoints.back().position};
  for (std::size_t i = 1; i < route.waypoints.size(); ++i) {
    const Waypoint& w = route.waypoints[i];
    if (w.position != leg.back()) leg.push_back(w.position);
    const bool leg_ends = w.nbv_rank || i + 1 == route.waypoints.size();
    if (!leg_ends) continue;
    appendLeg(out, leg, w.yaw, w.nbv_rank, lim);
    if (w.nbv_rank && std::abs(turn) > 0.0) appendTurnInPlace(out, turn, lim);
    leg = {out.waypoints.back().position};
  }
  return out;
}

RouteState sampleRoute(const Route& route, double t, const FlightLimits& lim) {
  const auto& w = route.waypoints;
  if (w.empty()) return {};
  if (t <= w.front().t) return {w.front().position, Eigen::Vector3d::Zero(), w.front().yaw};
  if (t >= w.back().t) return {w.back().position, Eigen::Vector3d::Zero(), w.back().yaw};
  const auto next = std::upper_bound(w.begin(), w.end(), t,
                                     [](double v, const Waypoint& p) { return v < p.t; });
  const Waypoint& a = *(next - 1);
  const Waypoint& b = *next;
  const Eigen::Vector3d d = b.position - a.position;
  const double len = d.norm();
  const double tau = t - a.t, duration = b.t - a.t;
  RouteState s;
  s.position = a.position;
  if (len > 0.0) {
    const ProfilePoint pp = profileAt(len, tau, lim);  // the profile ends at rest, then hovers
    s.position += d * (pp.distance / len);
    s.velocity = d * (pp.speed / len);
  }
  // The turn to the course over the segment, then the sweep in its last |sweep| / yaw_rate.
  const double sweep_time = std::abs(b.sweep) / lim.yaw_rate;
  const double course = wrapAngle(b.yaw - b.sweep - a.yaw);
  const double course_share = duration > sweep_time ? std::min(1.0, tau / (duration - sweep_time)) : 1.0;
  const double sweep_share = sweep_time > 0.0 ? std::clamp((tau - duration) / sweep_time + 1.0, 0.0, 1.0) : 0.0;
  s.yaw = wrapAngle(a.yaw + course * course_share + b.sweep * sweep_share);
  return s;
}

}  // namespace planning
