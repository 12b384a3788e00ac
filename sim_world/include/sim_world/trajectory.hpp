#pragma once
#include <Eigen/Core>
#include <vector>

namespace sim_world {

/// The vehicle's pose at time t: position (ENU, m) and heading (rad, from +x). Roll and pitch
/// are zero: a multicopter's sensors sit on a gimbal that keeps them level.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;  ///< rad
  double t = 0.0;    ///< s
};

/// A route point the vehicle is asked to reach: where, facing which way, and when (s from the
/// route's start). The same fields as planning::Waypoint, which the mission converts.
struct TimedWaypoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double t = 0.0;
  /// Signed turn, rad, swept in the leg's last |sweep| / yaw_rate seconds: the vehicle first
  /// turns towards yaw - sweep, then sweeps round to yaw as it arrives.
  double sweep = 0.0;
  /// Speed it passes the point at, m/s (0: it stops there; the last point of a route is a stop).
  double speed = 0.0;
};

/// Poses over time, interpolated between knots: linear in position, along the shorter arc in
/// yaw. The true poses say where the vehicle is; the estimated ones where its localisation
/// believes it is (the same, unless the vehicle has localisation noise). Sensors cast rays
/// from the true pose and report them in the estimated one, as a real map would receive them.
class Trajectory {
 public:
  Trajectory() = default;
  /// Knots with strictly increasing t. `estimated`, if given, has one pose per true knot at the
  /// same times. Throws std::invalid_argument for an empty, unordered or mismatched list.
  explicit Trajectory(std::vector<Pose> knots, std::vector<Pose> estimated = {});

  Pose pose(double t) const;           ///< clamped to the first/last knot outside the span
  Pose estimatedPose(double t) const;  ///< likewise
  double startTime() const;
  double endTime() const;
  const std::vector<Pose>& knots() const { return knots_; }
  const std::vector<Pose>& estimatedKnots() const { return estimated_.empty() ? knots_ : estimated_; }
  /// Poses at `rate_hz` from the start to the end (the times a sensor sweep begins).
  std::vector<Pose> sample(double rate_hz) const;

 private:
  std::vector<Pose> knots_;
  std::vector<Pose> estimated_;  // empty: no localisation noise
};

}  // namespace sim_world
