// The point-mass vehicle: limits respected, waypoints reached on time when feasible,
// interpolation, and localisation noise.
#include <gtest/gtest.h>

#include <cmath>

#include "kinematics/speed_profile.hpp"
#include "sim_world/vehicle.hpp"

using namespace sim_world;
using Eigen::Vector3d;

namespace {

/// Largest speed, acceleration and yaw rate along the knots (finite differences).
struct Peaks {
  double v = 0, a = 0, yaw_rate = 0;
  double a_along = 0;  ///< of the speed alone: at a corner flown through the direction turns at once
};
Peaks peaks(const Trajectory& t) {
  Peaks p;
  const auto& k = t.knots();
  std::vector<Vector3d> vel;
  for (std::size_t i = 1; i < k.size(); ++i) {
    const double dt = k[i].t - k[i - 1].t;
    vel.push_back((k[i].position - k[i - 1].position) / dt);
    p.v = std::max(p.v, vel.back().norm());
    p.yaw_rate = std::max(p.yaw_rate, std::abs(std::remainder(k[i].yaw - k[i - 1].yaw, 2 * M_PI)) / dt);
    if (vel.size() > 1) p.a = std::max(p.a, (vel.back() - vel[vel.size() - 2]).norm() / dt);
    if (vel.size() > 1) p.a_along = std::max(p.a_along, std::abs(vel.back().norm() - vel[vel.size() - 2].norm()) / dt);
  }
  return p;
}

}  // namespace

TEST(Vehicle, FastestLegIsATrapezoidUnderTheLimits) {
  const Vehicle v({3.0, 2.0, 1.0, 0.01});
  const Trajectory t = v.fly({Vector3d(0, 0, 2), 0.0, 5.0}, {{Vector3d(30, 0, 2), 0.0, 0.0}});
  EXPECT_NEAR(t.endTime() - t.startTime(), 30.0 / 3.0 + 3.0 / 2.0, 0.01);
  EXPECT_TRUE(t.knots().back().position.isApprox(Vector3d(30, 0, 2)));
  const Peaks p = peaks(t);
  EXPECT_NEAR(p.v, 3.0, 0.05);
  EXPECT_LE(p.a, 2.0 * 1.05);
  EXPECT_NEAR(v.legTime(1.0, 0.0), 2.0 * std::sqrt(0.5), 1e-12) << "short legs never reach vmax";
}

TEST(Vehicle, KeepsTheRoutesTimesWhenTheyAreFeasible) {
  const Vehicle v({3.0, 2.0, 1.0, 0.02});
  const std::vector<TimedWaypoint> route{{Vector3d(10, 0, 3), 0.0, 10.0},
                                         {Vector3d(10, 10, 3), M_PI / 2, 20.0},
                                         {Vector3d(10, 10, 3), M_PI / 2, 25.0}};  // hover
  const Trajectory t = v.fly({Vector3d(0, 0, 3), 0.0, 0.0}, route);
  for (const auto& w : route) EXPECT_TRUE(t.pose(w.t).position.isApprox(w.position, 1e-9)) << w.t;
  EXPECT_NEAR(t.pose(20.0).yaw, M_PI / 2, 1e-9);
  EXPECT_NEAR(t.endTime(), 25.0, 1e-9);
  const Peaks p = peaks(t);
  EXPECT_LE(p.v, 3.0 + 1e-6);
  EXPECT_LE(p.yaw_rate, 1.0 + 1e-6);
}

TEST(Vehicle, ArrivesLateWhenTheRouteAsksTooMuch) {
  const Vehicle v({2.0, 1.0, 0.5, 0.02});
  const Trajectory t = v.fly({Vector3d::Zero(), 0.0, 0.0},
                             {{Vector3d(20, 0, 0), 0.0, 1.0}, {Vector3d(20, 0, 0), 3.0, 2.0}});
  EXPECT_NEAR(t.endTime(), v.legTime(20.0, 0.0) + v.legTime(0.0, 3.0), 0.05);
  const Peaks p = peaks(t);
  EXPECT_LE(p.v, 2.0 + 1e-6);
  EXPECT_LE(p.yaw_rate, 0.5 + 1e-6);
}

// A waypoint's sweep: the vehicle turns to its course first (yaw - sweep), holds it, and sweeps
// round to yaw in the leg's last |sweep| / yaw_rate seconds, at the yaw rate, arriving on time.
TEST(Vehicle, SweepsInTheLegsLastSecondsAsItArrives) {
  const Vehicle v({2.0, 2.0, 1.0, 0.01});
  const double sweep = -M_PI;  // clockwise, half a turn: from the course 0.5 to 0.5 - pi
  const TimedWaypoint w{Vector3d(20, 0, 3), std::remainder(0.5 + sweep, 2 * M_PI), 12.0, sweep};
  const Trajectory t = v.fly({Vector3d(0, 0, 3), 0.0, 0.0}, {w});
  EXPECT_NEAR(t.endTime(), 12.0, 1e-9);
  EXPECT_TRUE(t.knots().back().position.isApprox(w.position, 1e-9));
  const double sweep_from = 12.0 - M_PI;
  EXPECT_NEAR(t.pose(1.0).yaw, 0.5, 1e-9) << "the course turn comes first, at the yaw rate";
  EXPECT_NEAR(t.pose(sweep_from - 0.01).yaw, 0.5, 1e-9) << "held until the sweep";
  EXPECT_NEAR(t.pose(sweep_from + 1.0).yaw, -0.5, 1e-6) << "swept clockwise";
  EXPECT_NEAR(std::remainder(t.knots().back().yaw - w.yaw, 2 * M_PI), 0.0, 1e-9);
  EXPECT_LE(peaks(t).yaw_rate, 1.0 + 1e-6);
  // A sweep longer than the leg has time for makes the vehicle arrive late, not turn faster.
  const Trajectory late = v.fly({Vector3d(0, 0, 3), 0.0, 0.0}, {{Vector3d(2, 0, 3), M_PI - 0.5, 1.0, M_PI - 0.5}});
  EXPECT_NEAR(late.endTime(), M_PI - 0.5, 1e-9);
  EXPECT_LE(peaks(late).yaw_rate, 1.0 + 1e-6);
}

TEST(Trajectory, InterpolatesPositionAndYawTheShortWay) {
  const Trajectory t({{Vector3d(0, 0, 0), 3.0, 0.0}, {Vector3d(2, 4, 6), -3.0, 2.0}});
  const Pose mid = t.pose(1.0);
  EXPECT_TRUE(mid.position.isApprox(Vector3d(1, 2, 3)));
  EXPECT_NEAR(std::abs(mid.yaw), M_PI, 1e-9) << "3 to -3 rad turns through pi, not through 0";
  EXPECT_TRUE(t.pose(-5.0).position.isApprox(Vector3d::Zero()));
  EXPECT_EQ(t.sample(10.0).size(), 21u);
  EXPECT_THROW(Trajectory({{Vector3d::Zero(), 0, 1.0}, {Vector3d::Zero(), 0, 1.0}}), std::invalid_argument);
  EXPECT_THROW(Trajectory(std::vector<Pose>{}), std::invalid_argument);
}

TEST(Vehicle, LocalisationNoiseDriftsWithTheConfiguredSpreadFromZero) {
  VehicleParams p;
  p.position_noise = 0.3;
  p.yaw_noise = 0.02;
  p.noise_correlation_time = 2.0;
  p.sample_dt = 0.05;
  const Vehicle v(p);
  const Trajectory t = v.fly({Vector3d::Zero(), 0.0, 0.0}, {{Vector3d::Zero(), 0.0, 2000.0}}, 11);
  EXPECT_TRUE(t.estimatedPose(0.0).position.isApprox(Vector3d::Zero())) << "no error at take-off";
  double sum2 = 0, yaw2 = 0;
  int n = 0;
  for (double s = 20.0; s < 2000.0; s += 1.0, ++n) {
    sum2 += (t.estimatedPose(s).position - t.pose(s).position).squaredNorm() / 3.0;
    yaw2 += std::pow(std::remainder(t.estimatedPose(s).yaw - t.pose(s).yaw, 2 * M_PI), 2);
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.3, 0.3 * 0.15);
  EXPECT_NEAR(std::sqrt(yaw2 / n), 0.02, 0.02 * 0.25);
  const Trajectory again = v.fly({Vector3d::Zero(), 0.0, 0.0}, {{Vector3d::Zero(), 0.0, 2000.0}}, 11);
  EXPECT_TRUE(again.estimatedPose(700.0).position.isApprox(t.estimatedPose(700.0).position));
  EXPECT_THROW(Vehicle(VehicleParams{0.0}), std::invalid_argument);
  EXPECT_THROW(v.fly({Vector3d::Zero(), 0.0, 0.0}, {{Vector3d::Zero(), 0.0, 1e12}}), std::invalid_argument);
  EXPECT_THROW(v.fly({Vector3d::Zero(), 0.0, 0.0}, {{Vector3d(NAN, 0, 0), 0.0, 1.0}}), std::invalid_argument);
}

TEST(Vehicle, RepeatedWaypointsAtRoundedTimesAddNoLeg) {
  // A planner's route repeats a waypoint where the vehicle turns in place; the times it gives
  // are sums of doubles, a few ulps off the vehicle's own clock.
  const Vehicle v({2.0, 2.0, 1.05, 0.02});
  const double turn = 2.0 * M_PI / 3.0;
  const double t_turn = turn / 1.05;
  const Vector3d p(-28, -28, 25.55);
  const std::vector<TimedWaypoint> route{
      {p, 0.0, 0.0}, {p, turn, t_turn}, {p, turn, t_turn}, {p, -turn, 2 * t_turn},
      {p, -turn, 2 * t_turn}, {p, 0.0, 3 * t_turn}};
  const Trajectory t = v.fly({p, 0.0, 13.5}, route);
  EXPECT_NEAR(t.endTime(), 13.5 + 3 * t_turn, 1e-6);
  EXPECT_NEAR(t.pose(13.5 + t_turn).yaw, turn, 1e-6);
}

namespace {

/// Speed along the trajectory at time t (finite difference over one knot spacing).
double speedAt(const Trajectory& t, double at, double dt) {
  return (t.pose(at + 0.5 * dt).position - t.pose(at - 0.5 * dt).position).norm() / dt;
}

}  // namespace

// Legs from a start speed to an end speed: a waypoint of speed > 0 is flown through at that
// speed on time; a straight line through one flies as one leg.
TEST(Vehicle, FliesThroughAWaypointAtItsSpeed) {
  const Vehicle v({2.0, 2.0, 1.0, 0.01});
  const kinematics::AxisLimits axis{2.0, 2.0};
  const double t1 = kinematics::SpeedProfile::fastest(10.0, 0.0, 2.0, axis).duration();
  const double t2 = t1 + kinematics::SpeedProfile::fastest(10.0, 2.0, 0.0, axis).duration();
  EXPECT_NEAR(t2, 20.0 / 2.0 + 2.0 / 2.0, 1e-9) << "as one leg of 20 m";
  const Trajectory t = v.fly({Vector3d::Zero(), 0.0, 0.0},
                             {{Vector3d(10, 0, 0), 0.0, t1, 0.0, 2.0}, {Vector3d(20, 0, 0), 0.0, t2, 0.0, 0.0}});
  EXPECT_NEAR(t.endTime(), t2, 1e-9);
  EXPECT_TRUE(t.pose(t1).position.isApprox(Vector3d(10, 0, 0), 1e-6));
  EXPECT_NEAR(speedAt(t, t1, 0.02), 2.0, 1e-3);
  const Peaks p = peaks(t);
  EXPECT_LE(p.v, 2.0 + 1e-6);
  EXPECT_LE(p.a, 2.0 * 1.05);
}

// At a corner flown through, the speed is the waypoint's and changes within amax; only the
// direction turns at once (the route's corner limit stands for the arc a real vehicle flies).
TEST(Vehicle, RoundsACornerAtItsSpeedWithinTheLimits) {
  const Vehicle v({2.0, 2.0, 1.0, 0.01});
  const kinematics::AxisLimits axis{2.0, 2.0};
  const double corner = 0.7;
  const double t1 = kinematics::SpeedProfile::fastest(5.0, 0.0, corner, axis).duration();
  const double t2 = t1 + std::max(kinematics::SpeedProfile::fastest(5.0, corner, 0.0, axis).duration(), M_PI / 2);
  const Trajectory t = v.fly({Vector3d::Zero(), 0.0, 0.0}, {{Vector3d(5, 0, 0), 0.0, t1, 0.0, corner},
                                                           {Vector3d(5, 5, 0), M_PI / 2, t2, 0.0, 0.0}});
  EXPECT_NEAR(t.endTime(), t2, 1e-9);
  EXPECT_NEAR(speedAt(t, t1 - 0.01, 0.02), corner, 0.03);
  EXPECT_NEAR(speedAt(t, t1 + 0.01, 0.02), corner, 0.03);
  const Peaks p = peaks(t);
  EXPECT_LE(p.v, 2.0 + 1e-6);
  EXPECT_LE(p.a_along, 2.0 * 1.05);
  EXPECT_LE(p.yaw_rate, 1.0 + 1e-6);
}

TEST(Vehicle, StartsAtTheSpeedItAlreadyHas) {
  const Vehicle v({2.0, 2.0, 1.0, 0.01});
  const Trajectory t = v.fly({Vector3d::Zero(), 0.0, 0.0}, {{Vector3d(10, 0, 0), 0.0, 0.0}}, 0, 2.0);
  EXPECT_NEAR(t.endTime(), 9.0 / 2.0 + 1.0, 1e-9) << "cruise 9 m, brake 1 m";
  EXPECT_NEAR(speedAt(t, 0.01, 0.02), 2.0, 1e-6);
  EXPECT_LE(peaks(t).a, 2.0 * 1.05);
}

TEST(Vehicle, RefusesSpeedsItCannotKeepTo) {
  const Vehicle v({2.0, 2.0, 1.0, 0.01});
  const Pose start{Vector3d::Zero(), 0.0, 0.0};
  // 0.5 m ahead at 2 m/s: braking takes 1 m.
  EXPECT_THROW(v.fly(start, {{Vector3d(0.5, 0, 0), 0.0, 0.0}}, 0, 2.0), std::invalid_argument);
  EXPECT_THROW(v.fly(start, {{Vector3d(5, 0, 0), 0.0, 0.0, 0.0, 3.0}, {Vector3d(9, 0, 0), 0.0, 9.0}}),
               std::invalid_argument) << "above vmax";
  EXPECT_THROW(v.fly(start, {{Vector3d(5, 0, 0), 0.0, 9.0, 0.0, 1.0}}), std::invalid_argument) << "ends in motion";
  EXPECT_THROW(v.fly(start, {{Vector3d(5, 0, 0), 0.0, 9.0}}, 0, -1.0), std::invalid_argument);
}
