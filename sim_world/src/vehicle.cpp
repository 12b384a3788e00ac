#include "sim_world/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "kinematics/speed_profile.hpp"
#include "require_positive.hpp"

namespace sim_world {

namespace {

constexpr const char* kOwner = "sim_world::VehicleParams";

/// A speed this close to a limit is the limit (rounding of the route's times and speeds).
constexpr double kSpeedTolerance = 1e-6;  // m/s

std::string waypointName(std::size_t i) { return "sim_world::Vehicle::fly: waypoint " + std::to_string(i); }

}  // namespace

Vehicle::Vehicle(VehicleParams params) : params_(params) {
  requirePositive(params_.vmax, kOwner, "vmax");
  requirePositive(params_.amax, kOwner, "amax");
  requirePositive(params_.yaw_rate, kOwner, "yaw_rate");
  requirePositive(params_.sample_dt, kOwner, "sample_dt");
  requirePositive(params_.noise_correlation_time, kOwner, "noise_correlation_time");
  if (!(params_.position_noise >= 0.0) || !(params_.yaw_noise >= 0.0))
    throw std::invalid_argument("sim_world::VehicleParams: position_noise and yaw_noise must be >= 0");
}

double Vehicle::legTime(double distance, double yaw_change) const {
  const double move = kinematics::restToRestTime(distance, {params_.vmax, params_.amax});
  return std::max(move, std::abs(yaw_change) / params_.yaw_rate);
}

Trajectory Vehicle::fly(const Pose& start, const std::vector<TimedWaypoint>& route, unsigned seed,
                        double start_speed) const {
  if (!start.position.allFinite() || !std::isfinite(start.yaw) || !std::isfinite(start.t))
    throw std::invalid_argument("sim_world::Vehicle::fly: start pose is not finite");
  if (!(start_speed >= 0.0 && start_speed <= params_.vmax + kSpeedTolerance))
    throw std::invalid_argument("sim_world::Vehicle::fly: start speed " + std::to_string(start_speed) +
                                " m/s is not within [0, vmax]");
  const kinematics::AxisLimits axis{params_.vmax, params_.amax};
  std::vector<Pose> knots{start};
  Pose from = start;
  double speed = std::min(start_speed, params_.vmax);
  for (std::size_t i = 0; i < route.size(); ++i) {
    const TimedWaypoint& w = route[i];
    if (!w.position.allFinite() || !std::isfinite(w.yaw) || !std::isfinite(w.t))
      throw std::invalid_argument(waypointName(i) + " is not finite");
    if (!(w.speed >= 0.0 && w.speed <= params_.vmax + kSpeedTolerance))
      throw std::invalid_argument(waypointName(i) + ": speed " + std::to_string(w.speed) + " m/s is not within [0, vmax]");
    const Eigen::Vector3d delta = w.position - from.position;
    const double distance = delta.norm();
    const double slowest = kinematics::SpeedProfile::slowestReachable(distance, speed, axis);
    if (w.speed < slowest - kSpeedTolerance)
      throw std::invalid_argument(waypointName(i) + " asks for " + std::to_string(w.speed) + " m/s: from " +
                                  std::to_string(speed) + " m/s the vehicle brakes to no less than " +
                                  std::to_string(slowest) + " m/s in " + std::to_string(distance) + " m");
    const double arrival_speed = std::min(w.speed, params_.vmax);
    // The turn to the course (towards yaw - sweep) comes first, the sweep last.
    const double turn = std::remainder(w.yaw - w.sweep - from.yaw, 2.0 * M_PI);
    const double yaw_change = std::abs(turn) + std::abs(w.sweep);
    const double shortest = speed == 0.0 && arrival_speed == 0.0
                                ? legTime(distance, yaw_change)
                                : std::max(kinematics::SpeedProfile::fastest(distance, speed, arrival_speed, axis).duration(),
                                           yaw_change / params_.yaw_rate);
    const double asked = std::max(start.t + w.t - from.t, shortest);
    // Already there, already facing that way (a repeated waypoint; rounding of the times).
    constexpr double kNoLeg = 1e-9;  // s
    if (asked <= kNoLeg && speed == 0.0) continue;
    constexpr double kLongestLeg = 1e6;  // s: longer is a bad time, not a flight
    if (asked > kLongestLeg)
      throw std::invalid_argument(waypointName(i) + " asks for a leg of " + std::to_string(asked) + " s");
    const kinematics::SpeedProfile profile = kinematics::SpeedProfile::lasting(distance, speed, arrival_speed, asked, axis);
    const double duration = profile.duration();
    const double turn_time = std::abs(turn) / params_.yaw_rate;
    const double sweep_time = std::abs(w.sweep) / params_.yaw_rate;
    const auto steps = std::max(1, static_cast<int>(std::ceil(duration / params_.sample_dt)));
    for (int k = 1; k <= steps; ++k) {
      const double tau = duration * k / steps;
      const double s = distance > 0.0 ? profile.at(tau).distance / distance : 1.0;
      const double yaw_share = turn_time > 0.0 ? std::min(1.0, tau / turn_time) : 1.0;
      const double sweep_share = sweep_time > 0.0 ? std::clamp((tau - duration) / sweep_time + 1.0, 0.0, 1.0) : 0.0;
      knots.push_back({from.position + std::min(1.0, s) * delta,
                       std::remainder(from.yaw + yaw_share * turn + sweep_share * w.sweep, 2.0 * M_PI), from.t + tau});
    }
    from = knots.back();
    from.position = w.position;  // exact at the waypoint, whatever the rounding
    knots.back().position = w.position;
    speed = profile.endSpeed();
  }
  if (speed > kSpeedTolerance)
    throw std::invalid_argument("sim_world::Vehicle::fly: the route ends at " + std::to_string(speed) +
                                " m/s, not at rest");
  if (params_.position_noise == 0.0 && params_.yaw_noise == 0.0) return Trajectory(std::move(knots));

  // First-order Gauss-Markov error, zero at take-off, stationary deviation as configured.
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Pose> estimated(knots);
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
  double dyaw = 0.0;
  for (std::size_t k = 1; k < knots.size(); ++k) {
    const double phi = std::exp(-(knots[k].t - knots[k - 1].t) / params_.noise_correlation_time);
    const double kick = std::sqrt(1.0 - phi * phi);
    for (int j = 0; j < 3; ++j) dp[j] = phi * dp[j] + params_.position_noise * kick * gauss(rng);
    dyaw = phi * dyaw + params_.yaw_noise * kick * gauss(rng);
    estimated[k].position += dp;
    estimated[k].yaw = std::remainder(estimated[k].yaw + dyaw, 2.0 * M_PI);
  }
  return Trajectory(std::move(knots), std::move(estimated));
}

}  // namespace sim_world
