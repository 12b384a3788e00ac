#include "sim_world/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sim_world {

namespace {

// Into [-pi, pi); std::remainder is exact but slow, and this runs for every sensor beam.
double wrapAngle(double a) { return a - 2.0 * M_PI * std::floor((a + M_PI) / (2.0 * M_PI)); }

Pose interpolate(const std::vector<Pose>& knots, double t) {
  if (t <= knots.front().t) return {knots.front().position, knots.front().yaw, t};
  if (t >= knots.back().t) return {knots.back().position, knots.back().yaw, t};
  const auto hi = std::upper_bound(knots.begin(), knots.end(), t,
                                   [](double v, const Pose& p) { return v < p.t; });
  const Pose& b = *hi;
  const Pose& a = *(hi - 1);
  const double s = (t - a.t) / (b.t - a.t);
  return {a.position + s * (b.position - a.position), wrapAngle(a.yaw + s * wrapAngle(b.yaw - a.yaw)), t};
}

}  // namespace

Trajectory::Trajectory(std::vector<Pose> knots, std::vector<Pose> estimated)
    : knots_(std::move(knots)), estimated_(std::move(estimated)) {
  if (knots_.empty()) throw std::invalid_argument("sim_world::Trajectory: no knots");
  for (std::size_t i = 0; i < knots_.size(); ++i) {
    if (!knots_[i].position.allFinite() || !std::isfinite(knots_[i].yaw) || !std::isfinite(knots_[i].t))
      throw std::invalid_argument("sim_world::Trajectory: knot " + std::to_string(i) + " is not finite");
    if (i > 0 && !(knots_[i].t > knots_[i - 1].t))
      throw std::invalid_argument("sim_world::Trajectory: knot " + std::to_string(i) +
                                  " has t not after the previous knot's");
  }
  if (!estimated_.empty()) {
    if (estimated_.size() != knots_.size())
      throw std::invalid_argument("sim_world::Trajectory: " + std::to_string(estimated_.size()) +
                                  " estimated poses for " + std::to_string(knots_.size()) + " knots");
    for (std::size_t i = 0; i < knots_.size(); ++i) {
      if (estimated_[i].t != knots_[i].t)
        throw std::invalid_argument("sim_world::Trajectory: estimated pose " + std::to_string(i) +
                                    " is not at its knot's time");
    }
  }
}

Pose Trajectory::pose(double t) const {
  if (knots_.empty()) throw std::logic_error("sim_world::Trajectory::pose on an empty trajectory");
  return interpolate(knots_, t);
}

Pose Trajectory::estimatedPose(double t) const {
  if (estimated_.empty()) return pose(t);
  return interpolate(estimated_, t);
}

double Trajectory::startTime() const { return knots_.empty() ? 0.0 : knots_.front().t; }
double Trajectory::endTime() const { return knots_.empty() ? 0.0 : knots_.back().t; }

std::vector<Pose> Trajectory::sample(double rate_hz) const {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw std::invalid_argument("sim_world::Trajectory::sample: rate_hz must be positive");
  std::vector<Pose> out;
  if (knots_.empty()) return out;
  const auto n = static_cast<std::size_t>(std::floor((endTime() - startTime()) * rate_hz + 1e-9));
  out.reserve(n + 1);
  for (std::size_t i = 0; i <= n; ++i) out.push_back(pose(startTime() + i / rate_hz));
  return out;
}

}  // namespace sim_world
