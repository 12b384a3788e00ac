#pragma once

namespace kinematics {

/// Speed and acceleration limits along a path (SI units).
struct AxisLimits {
  double vmax = 2.0;  ///< m/s
  double amax = 2.0;  ///< m/s^2
};

/// Distance travelled and speed at one instant of a profile.
struct ProfileState {
  double distance = 0.0;  ///< m from the segment's start
  double speed = 0.0;     ///< m/s
};

/// Seconds to fly `length` m from rest to rest at the limits: a trapezoid (accelerate at amax,
/// cruise at vmax, brake at amax), a triangle when the segment is too short to reach vmax.
double restToRestTime(double length, const AxisLimits& limits);

/// The motion along one straight segment of `length` m from speed v0 to speed v1: a change
/// at amax from v0 to a cruise speed vc, vc held, then a change at amax from vc to v1 (a
/// trapezoid when vc is above both ends, a triangle when there is no cruise, a dip when vc is
/// below both). Never above vmax or amax. The fastest profile takes the highest vc that the
/// length allows; a profile given a longer duration takes the vc that lasts it (the duration
/// falls as vc rises, so it is found by bisection; from rest to rest in closed form).
class SpeedProfile {
 public:
  /// The fastest motion over the segment. v0 and v1 are clamped to [0, vmax], and v1 to what
  /// amax can reach from v0 over the length (reachable()).
  static SpeedProfile fastest(double length, double v0, double v1, const AxisLimits& limits);
  /// The motion that lasts `duration` s, or as near as the ends allow: never faster than
  /// fastest(); when even the lowest cruise speed the length allows is quicker (both ends fast,
  /// the segment short), that profile, which ends early.
  static SpeedProfile lasting(double length, double v0, double v1, double duration, const AxisLimits& limits);

  /// The interval of speeds at the segment's end that amax reaches from v0 over `length`.
  static double slowestReachable(double length, double v0, const AxisLimits& limits);
  static double fastestReachable(double length, double v0, const AxisLimits& limits);

  double duration() const { return duration_; }
  double length() const { return length_; }
  double cruiseSpeed() const { return vc_; }
  double startSpeed() const { return v0_; }
  double endSpeed() const { return v1_; }
  /// Where and how fast, tau s after the start (clamped to [0, duration()]).
  ProfileState at(double tau) const;

 private:
  SpeedProfile(double length, double v0, double v1, double vc, double amax);

  double length_ = 0.0, v0_ = 0.0, v1_ = 0.0, vc_ = 0.0, amax_ = 1.0;
  double t0_ = 0.0, tc_ = 0.0, t1_ = 0.0;  ///< the first change, the cruise, the last change, s
  double duration_ = 0.0;                  ///< their sum, s
  double d0_ = 0.0;   ///< distance of the first change, m
  double end_ = 0.0;  ///< distance at the end (the length; from rest to rest, the trapezoid's own)
};

}  // namespace kinematics
