#include <gtest/gtest.h>

#include <cmath>

#include "planning/trajectory.hpp"

using namespace planning;

TEST(Trajectory, TrapezoidAndTriangleTimes) {
  const FlightLimits lim{2.0, 2.0, 1.0};
  EXPECT_DOUBLE_EQ(segmentFlightTime(10.0, lim), 6.0);                // 1 s up, 4 s cruise, 1 s down
  EXPECT_DOUBLE_EQ(segmentFlightTime(1.0, lim), 2.0 * std::sqrt(0.5));  // never reaches vmax
  EXPECT_DOUBLE_EQ(segmentFlightTime(0.0, lim), 0.0);
  EXPECT_DOUBLE_EQ(segmentDistanceAt(10.0, 3.0, lim), 5.0);  // half way at half time
  EXPECT_DOUBLE_EQ(segmentDistanceAt(10.0, 99.0, lim), 10.0);
}

TEST(Trajectory, RespectsSpeedAccelerationAndYawRate) {
  const FlightLimits lim{3.0, 1.5, 0.8};
  Route r = startRoute({0, 0, 1}, 0.0);
  appendLeg(r, {{0, 0, 1}, {8, 0, 1}, {8, 0.4, 3}, {2, 6, 3}}, 2.5, 1, lim);
  appendLeg(r, {{2, 6, 3}, {2.2, 6, 3}}, -2.5, 2, lim);  // short hop, long turn: hovers to turn
  ASSERT_GE(r.waypoints.size(), 6u);
  EXPECT_DOUBLE_EQ(r.flight_time_s, r.waypoints.back().t);
  EXPECT_NEAR(r.length_m, 8 + std::hypot(0.4, 2.0) + std::hypot(6.0, 5.6) + 0.2, 1e-9);
  for (std::size_t i = 1; i < r.waypoints.size(); ++i) EXPECT_GE(r.waypoints[i].t, r.waypoints[i - 1].t);

  const double dt = 1e-3;
  RouteState prev = sampleRoute(r, 0.0, lim);
  for (double t = dt; t <= r.flight_time_s; t += dt) {
    const RouteState s = sampleRoute(r, t, lim);
    ASSERT_LE(s.velocity.norm(), lim.vmax + 1e-9) << "t = " << t;
    ASSERT_LE((s.velocity - prev.velocity).norm() / dt, lim.amax + 1e-6) << "t = " << t;
    ASSERT_NEAR(((s.position - prev.position) / dt - 0.5 * (s.velocity + prev.velocity)).norm(), 0.0, 1e-2)
        << "t = " << t;
    ASSERT_LE(std::abs(std::remainder(s.yaw - prev.yaw, 2 * M_PI)) / dt, lim.yaw_rate + 1e-6) << "t = " << t;
    prev = s;
  }
  // Facing each gap on arrival, at rest.
  int arrivals = 0;
  for (const Waypoint& w : r.waypoints) {
    if (!w.nbv_rank) continue;
    ++arrivals;
    EXPECT_NEAR(std::remainder(w.yaw - (*w.nbv_rank == 1 ? 2.5 : -2.5), 2 * M_PI), 0.0, 1e-12);
    EXPECT_NEAR(sampleRoute(r, w.t, lim).velocity.norm(), 0.0, 1e-9);
  }
  EXPECT_EQ(arrivals, 2);
  // The second leg's turn (5.0 - 2pi the short way = 1.28 rad) outlasts its 0.2 m hop.
  const double turn = std::abs(std::remainder(-5.0, 2 * M_PI));
  EXPECT_NEAR(r.waypoints.back().t - r.waypoints[r.waypoints.size() - 3].t, turn / lim.yaw_rate, 1e-9);
  EXPECT_NEAR(legFlightTime({{2, 6, 3}, {2.2, 6, 3}}, 2.5, -2.5, lim), turn / lim.yaw_rate, 1e-12);
}

