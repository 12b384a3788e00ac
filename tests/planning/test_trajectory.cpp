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

TEST(Trajectory, TurnsInPlaceTheWayAsked) {
  const FlightLimits lim{2.0, 2.0, 1.0};
  for (const double turn : {M_PI, -1.5 * M_PI, 2.0 * M_PI}) {
    Route r = startRoute({1, 2, 3}, 0.3);
    appendLeg(r, {{1, 2, 3}, {5, 2, 3}}, 0.0, 4, lim);
    const double arrival = r.flight_time_s;
    appendTurnInPlace(r, turn, lim);
    EXPECT_NEAR(r.flight_time_s - arrival, std::abs(turn) / lim.yaw_rate, 1e-12) << turn;
    EXPECT_NEAR(r.length_m, 4.0, 1e-12);
    // The yaw swept, summed along the turn, is the turn asked for (not the short way to its end).
    double swept = 0.0, prev_yaw = sampleRoute(r, arrival, lim).yaw;
    const int samples = 1000;
    for (int i = 1; i <= samples; ++i) {
      const RouteState s = sampleRoute(r, arrival + (r.flight_time_s - arrival) * i / samples, lim);
      EXPECT_NEAR((s.position - Eigen::Vector3d(5, 2, 3)).norm(), 0.0, 1e-12);
      swept += std::remainder(s.yaw - prev_yaw, 2 * M_PI);
      prev_yaw = s.yaw;
    }
    EXPECT_NEAR(swept, turn, 1e-6) << turn;
    // The NBV stays where the vehicle arrived, not at the end of the turn.
    EXPECT_FALSE(r.waypoints.back().nbv_rank.has_value());
  }
}

// The view's turn swept on arrival: where the last segment has time to spare beyond its own
// turn, the turn costs no time; the rest of it is turned in place; either way the yaw swept,
// summed from the start of the sweep to the route's end, is the turn asked for.
TEST(Trajectory, SweepsOnArrivalWhatTheLastSegmentHasTimeFor) {
  const FlightLimits lim{2.0, 2.0, 1.0};
  struct Case {
    Eigen::Vector3d to;
    double turn, extra_time;  ///< time the turn adds to the route, s
  };
  const double short_leg = segmentFlightTime(1.0, lim);  // 1.41 s: less than half a turn takes
  for (const Case& c : {Case{{10, 0, 0}, M_PI, 0.0}, Case{{10, 0, 0}, -0.5 * M_PI, 0.0},
                        Case{{1, 0, 0}, M_PI, M_PI - short_leg}, Case{{0, 0, 0}, M_PI, M_PI}}) {
    Route r = startRoute({0, 0, 0}, 0.0);
    appendLeg(r, {{0, 0, 0}, c.to}, 0.0, 4, lim);
    const double arrival = r.flight_time_s, length = r.length_m;
    const std::size_t legs = r.waypoints.size();
    appendSweepOnArrival(r, c.turn, lim);
    EXPECT_NEAR(r.flight_time_s - arrival, c.extra_time, 1e-9) << c.to.x();
    EXPECT_NEAR(r.length_m, length, 1e-12);
    if (c.extra_time == 0.0) {
      EXPECT_EQ(r.waypoints.size(), legs) << "no turn in place";
    }
    const double from = std::max(0.0, arrival - std::abs(c.turn) / lim.yaw_rate);
    double swept = 0.0, prev_yaw = sampleRoute(r, from, lim).yaw;
    for (int i = 1; i <= 1000; ++i) {
      const RouteState s = sampleRoute(r, from + (r.flight_time_s - from) * i / 1000, lim);
      const double step = std::remainder(s.yaw - prev_yaw, 2 * M_PI);
      EXPECT_LE(std::abs(step), lim.yaw_rate * (r.flight_time_s - from) / 1000 + 1e-9) << "within the yaw rate";
      swept += step;
      prev_yaw = s.yaw;
    }
    EXPECT_NEAR(swept, c.turn, 1e-6) << c.to.x();
    EXPECT_NEAR(sampleRoute(r, 0.5 * from, lim).yaw, 0.0, 1e-9) << "the course is held before the sweep";
  }
}
