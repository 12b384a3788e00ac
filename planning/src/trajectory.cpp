#include "planning/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "kinematics/speed_profile.hpp"

namespace planning {

namespace {

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

kinematics::AxisLimits axis(const FlightLimits& lim) { return {lim.vmax, lim.amax}; }

/// Seconds the turn from waypoint a to waypoint b takes at the yaw rate: to the course
/// (towards b.yaw - b.sweep), then the sweep.
double turnTime(const Waypoint& a, const Waypoint& b, const FlightLimits& lim) {
  return (std::abs(wrapAngle(b.yaw - b.sweep - a.yaw)) + std::abs(b.sweep)) / lim.yaw_rate;
}

/// The speed limits of a route's waypoints before the pass: the start speed, the corners, 0
/// at stops and at the end.
std::vector<double> speedLimits(const Route& route, double start_speed, const FlightLimits& lim) {
  const auto& w = route.waypoints;
  std::vector<double> cap(w.size(), 0.0);
  cap.front() = start_speed;
  for (std::size_t j = 1; j + 1 < w.size(); ++j) {
    const Eigen::Vector3d in = w[j].position - w[j - 1].position, out = w[j + 1].position - w[j].position;
    const bool stop = in.isZero() || out.isZero() || w[j].sweep != 0.0;
    cap[j] = stop ? 0.0 : cornerSpeed(in, out, lim);
  }
  return cap;
}

/// The forward/backward pass: the largest speeds within `cap` that amax reaches and brakes
/// from over the segments. v[0] comes out below cap[0] where the start is too fast to stop.
std::vector<double> passSpeeds(const Route& route, const std::vector<double>& cap, const FlightLimits& lim) {
  const auto& w = route.waypoints;
  std::vector<double> v(cap);
  auto length = [&](std::size_t i) { return (w[i].position - w[i - 1].position).norm(); };
  for (std::size_t j = 1; j < v.size(); ++j)
    v[j] = std::min(v[j], std::sqrt(v[j - 1] * v[j - 1] + 2.0 * lim.amax * length(j)));
  for (std::size_t j = v.size() - 1; j-- > 0;)
    v[j] = std::min(v[j], std::sqrt(v[j + 1] * v[j + 1] + 2.0 * lim.amax * length(j + 1)));
  return v;
}

/// Rest-to-rest times of a leg's vertices after its start (the model before fly-through).
std::vector<double> restToRestTimes(const Path& path, const FlightLimits& lim) {
  std::vector<double> tau;
  double t = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) tau.push_back(t += segmentFlightTime((path[i] - path[i - 1]).norm(), lim));
  return tau;
}

/// Fly-through times of a leg's vertices after its start, the leg alone from rest to rest.
std::vector<double> flyThroughTimes(const Path& path, const FlightLimits& lim) {
  Route leg;
  for (const Eigen::Vector3d& p : path) leg.waypoints.push_back({p, 0.0, 0.0, std::nullopt});
  timeRoute(leg, lim);
  std::vector<double> tau;
  for (std::size_t i = 1; i < leg.waypoints.size(); ++i) tau.push_back(leg.waypoints[i].t);
  return tau;
}

}  // namespace

double segmentFlightTime(double length, const FlightLimits& lim) { return kinematics::restToRestTime(length, axis(lim)); }

double segmentDistanceAt(double length, double tau, const FlightLimits& lim) {
  return kinematics::SpeedProfile::fastest(std::abs(length), 0.0, 0.0, axis(lim)).at(tau).distance;
}

double cornerSpeed(const Eigen::Vector3d& in, const Eigen::Vector3d& out, const FlightLimits& lim) {
  // Half the interior angle: theta = pi straight on, 0 for a reversal.
  const double cos_theta = -in.normalized().dot(out.normalized());
  const double sin_half = std::sqrt(std::max(0.0, 0.5 * (1.0 - cos_theta)));
  constexpr double kStraight = 1e-12;
  if (sin_half >= 1.0 - kStraight) return lim.vmax;
  const double radius = lim.corner_deviation_m * sin_half / (1.0 - sin_half);
  return std::min(lim.vmax, std::sqrt(lim.amax * radius));
}

bool timeRoute(Route& route, const FlightLimits& lim, double start_speed) {
  auto& w = route.waypoints;
  if (w.empty()) return true;
  if (w.size() == 1) {
    w.front().speed = 0.0;
    route.flight_time_s = w.front().t;
    return start_speed == 0.0;
  }
  // A speed this close to the start's limit is the start's (rounding of the old route's times).
  constexpr double kSpeedTolerance = 1e-9;  // m/s
  std::vector<double> cap = speedLimits(route, start_speed, lim);
  std::vector<kinematics::SpeedProfile> profiles;
  std::vector<double> v;
  // Each round lowers the limits at the ends of segments too fast to turn in; a segment whose
  // ends may both slow to sqrt(amax L / 2) can last any time, so few rounds are needed.
  for (std::size_t round = 0; round <= w.size(); ++round) {
    v = passSpeeds(route, cap, lim);
    if (v.front() < start_speed - kSpeedTolerance) return false;
    v.front() = start_speed;
    profiles.clear();
    bool lowered = false;
    for (std::size_t i = 1; i < w.size(); ++i) {
      const double length = (w[i].position - w[i - 1].position).norm();
      const double turn = turnTime(w[i - 1], w[i], lim);
      profiles.push_back(kinematics::SpeedProfile::lasting(length, v[i - 1], v[i], turn, axis(lim)));
      constexpr double kTimeTolerance = 1e-9;  // s: the bisection's rounding
      if (profiles.back().duration() >= turn - kTimeTolerance) continue;
      const double slow = std::sqrt(0.5 * lim.amax * length);
      if (i == 1 && start_speed > slow) return false;
      for (const std::size_t j : {i - 1, i}) {
        if (cap[j] > slow) {
          cap[j] = slow;
          lowered = true;
        }
      }
    }
    if (!lowered) break;
  }
  for (std::size_t i = 1; i < w.size(); ++i) {
    w[i].speed = v[i];
    w[i].t = w[i - 1].t + profiles[i - 1].duration();
  }
  w.front().speed = start_speed;
  route.flight_time_s = w.back().t;
  return true;
}

double legFlightTime(const Path& path, double yaw_from, double yaw_to, const FlightLimits& lim) {
  if (path.empty()) return std::abs(wrapAngle(yaw_to - yaw_from)) / lim.yaw_rate;
  Route leg = startRoute(path.front(), yaw_from);
  appendLeg(leg, path, yaw_to, std::nullopt, lim);
  return leg.flight_time_s;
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
  // The yaw at each vertex by the leg's own times, from rest to rest; with fly_through the
  // route's re-timing below slows a segment that its share of the turn would make too fast.
  const std::vector<double> times = lim.fly_through ? flyThroughTimes(path, lim) : restToRestTimes(path, lim);
  double tau = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    tau = times[i - 1];
    route.length_m += (path[i] - path[i - 1]).norm();
    route.waypoints.push_back({path[i], yawAt(tau), from.t + tau, std::nullopt});
  }
  if (path.size() < 2 || turn_time > tau) {
    // Still turning on arrival (or no motion at all): hover in place until facing the gap.
    route.waypoints.push_back({path.empty() ? from.position : path.back(), wrapAngle(yaw_to),
                               from.t + std::max(tau, turn_time), std::nullopt});
  }
  route.waypoints.back().nbv_rank = nbv_rank;
  route.flight_time_s = route.waypoints.back().t;
  if (lim.fly_through) timeRoute(route, lim);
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
    if (lim.fly_through) timeRoute(route, lim);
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
  if (t <= w.front().t) {
    // A route continued in flight starts at speed, along its first segment.
    const Eigen::Vector3d heading =
        w.size() > 1 ? Eigen::Vector3d((w[1].position - w[0].position).normalized()) : Eigen::Vector3d::Zero();
    return {w.front().position, heading * w.front().speed, w.front().yaw};
  }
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
    const kinematics::ProfileState pp = kinematics::SpeedProfile::lasting(len, a.speed, b.speed, duration, axis(lim)).at(tau);
    s.position += d * (std::min(pp.distance, len) / len);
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

std::optional<Route> continueRoute(const Route& route, double t, std::size_t last, const Route* next,
                                   const FlightLimits& lim) {
  const auto& w = route.waypoints;
  if (w.empty() || last >= w.size()) return std::nullopt;
  const RouteState now = sampleRoute(route, t, lim);
  Route out = startRoute(now.position, now.yaw);
  const auto ahead = std::upper_bound(w.begin(), w.end(), t, [](double v, const Waypoint& p) { return v < p.t; });
  for (auto it = ahead; it <= w.begin() + static_cast<std::ptrdiff_t>(last) && it != w.end(); ++it) {
    out.length_m += (it->position - out.waypoints.back().position).norm();
    out.waypoints.push_back(*it);
  }
  if (out.waypoints.size() > 1 && ahead != w.end()) {
    // Part of the sweep into the waypoint ahead may be swept already: what is left of it.
    Waypoint& into = out.waypoints[1];
    const double left_s = into.t - t, sweep_s = std::abs(into.sweep) / lim.yaw_rate;
    if (left_s < sweep_s) into.sweep *= left_s / sweep_s;
  }
  if (next) {
    for (std::size_t i = 1; i < next->waypoints.size(); ++i) {
      out.length_m += (next->waypoints[i].position - out.waypoints.back().position).norm();
      out.waypoints.push_back(next->waypoints[i]);
    }
  }
  if (!timeRoute(out, lim, now.velocity.norm())) return std::nullopt;
  return out;
}

}  // namespace planning
