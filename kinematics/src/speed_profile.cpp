#include "kinematics/speed_profile.hpp"

#include <algorithm>
#include <cmath>

namespace kinematics {

namespace {

/// Bisection steps of lasting(): the cruise speed to well below a micrometre per second.
constexpr int kBisections = 60;

/// sqrt(x) for a difference of squared speeds, 0 where x is within rounding of 0 against
/// `scale` (their size): a speed that rounding alone keeps from 0 is 0, so that a vehicle
/// braking exactly within a length stops there (amax exceeded by no more than that rounding).
double speedOfSlack(double x, double scale) {
  constexpr double kRounding = 1e-9;
  return x <= kRounding * scale ? 0.0 : std::sqrt(x);
}

/// Peak speed that covers `length` rest to rest in exactly `duration` at acceleration a.
double restToRestPeak(double length, double duration, double a) {
  const double disc = a * a * duration * duration - 4.0 * a * length;
  return 0.5 * (a * duration - std::sqrt(std::max(0.0, disc)));
}

}  // namespace

double restToRestTime(double length, const AxisLimits& lim) {
  length = std::abs(length);
  if (length * lim.amax <= lim.vmax * lim.vmax) return 2.0 * std::sqrt(length / lim.amax);
  return length / lim.vmax + lim.vmax / lim.amax;
}

SpeedProfile::SpeedProfile(double length, double v0, double v1, double vc, double amax)
    : length_(length), v0_(v0), v1_(v1), vc_(vc), amax_(amax) {
  t0_ = std::abs(vc - v0) / amax;
  t1_ = std::abs(v1 - vc) / amax;
  d0_ = v0 * t0_ + 0.5 * (vc >= v0 ? 1.0 : -1.0) * amax * t0_ * t0_;
  const double d1 = vc * t1_ + 0.5 * (v1 >= vc ? 1.0 : -1.0) * amax * t1_ * t1_;
  // A cruise of rounding size is none (at a cruise speed near 0 it would last for ever).
  constexpr double kRounding = 1e-9;
  const double cruise = length - d0_ - d1;
  tc_ = vc > 0.0 && cruise > kRounding * length ? cruise / vc : 0.0;
  duration_ = t0_ + tc_ + t1_;
  end_ = length;
}

double SpeedProfile::slowestReachable(double length, double v0, const AxisLimits& lim) {
  return speedOfSlack(v0 * v0 - 2.0 * lim.amax * length, v0 * v0);
}

double SpeedProfile::fastestReachable(double length, double v0, const AxisLimits& lim) {
  return std::min(lim.vmax, std::sqrt(v0 * v0 + 2.0 * lim.amax * length));
}

SpeedProfile SpeedProfile::fastest(double length, double v0, double v1, const AxisLimits& lim) {
  length = std::max(0.0, length);
  v0 = std::clamp(v0, 0.0, lim.vmax);
  v1 = std::clamp(v1, slowestReachable(length, v0, lim), fastestReachable(length, v0, lim));
  // The peak where a rise from v0 and a fall to v1 meet, unless vmax comes first.
  const double meet = std::sqrt(lim.amax * length + 0.5 * (v0 * v0 + v1 * v1));
  return {length, v0, v1, std::max({std::min(lim.vmax, meet), v0, v1}), lim.amax};
}

SpeedProfile SpeedProfile::lasting(double length, double v0, double v1, double duration, const AxisLimits& lim) {
  SpeedProfile quickest = fastest(length, v0, v1, lim);
  v0 = quickest.v0_;
  v1 = quickest.v1_;
  const double a = lim.amax;
  if (v0 == 0.0 && v1 == 0.0) {
    // Rest to rest: the trapezoid's peak in closed form, the cruise filling the time (a hover
    // when the segment has no length).
    duration = std::max(duration, quickest.duration());
    SpeedProfile p(quickest.length_, 0.0, 0.0, restToRestPeak(quickest.length_, duration, a), a);
    p.tc_ = duration - p.t0_ - p.t1_;
    p.duration_ = duration;
    p.end_ = p.vc_ * (duration - p.t1_);
    return p;
  }
  if (!(duration > quickest.duration())) return quickest;
  // The lowest cruise speed at which the two changes still fit in the length.
  const double lowest = speedOfSlack(0.5 * (v0 * v0 + v1 * v1) - a * quickest.length_, v0 * v0 + v1 * v1);
  const SpeedProfile slowest(quickest.length_, v0, v1, lowest, a);
  if (lowest > 0.0 && duration >= slowest.duration()) return slowest;
  double lo = lowest, hi = quickest.vc_;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (SpeedProfile(quickest.length_, v0, v1, mid, a).duration() > duration) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return {quickest.length_, v0, v1, hi, a};
}

ProfileState SpeedProfile::at(double tau) const {
  const double total = duration_;
  tau = std::clamp(tau, 0.0, total);
  if (tau <= t0_) {
    const double s = vc_ >= v0_ ? 1.0 : -1.0;
    return {v0_ * tau + 0.5 * s * amax_ * tau * tau, v0_ + s * amax_ * tau};
  }
  if (tau >= total - t1_) {
    // Counted back from the end, so that the segment ends exactly at its length.
    const double s = v1_ >= vc_ ? 1.0 : -1.0;
    const double left = std::max(0.0, total - tau);
    return {end_ - (v1_ * left - 0.5 * s * amax_ * left * left), v1_ - s * amax_ * left};
  }
  return {d0_ + vc_ * (tau - t0_), vc_};
}

}  // namespace kinematics
