#include <gtest/gtest.h>

#include <cmath>

#include "kinematics/speed_profile.hpp"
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

// The rest-to-rest model (fly_through false): the vehicle stops at every waypoint, so even the
// velocity vector changes within amax (the fly-through model's corners are checked below).
TEST(Trajectory, RespectsSpeedAccelerationAndYawRate) {
  FlightLimits lim{3.0, 1.5, 0.8};
  lim.fly_through = false;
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

namespace {

FlightLimits flyThrough() {
  FlightLimits lim{2.0, 2.0, 1.0};
  lim.fly_through = true;
  lim.corner_deviation_m = 0.1;
  return lim;
}

Route legRoute(const Path& path, const FlightLimits& lim, double yaw = 0.0) {
  Route r = startRoute(path.front(), yaw);
  appendLeg(r, path, yaw, std::nullopt, lim);
  return r;
}

double restToRestTime(const Path& path, const FlightLimits& lim) {
  double t = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) t += segmentFlightTime((path[i] - path[i - 1]).norm(), lim);
  return t;
}

/// Along a sampled route: speed within vmax, the speed's change within amax (the direction
/// turns at the vertices: the corner limit stands for that), the yaw rate within its limit, and
/// the position moving by the velocity.
void expectWithinLimits(const Route& r, const FlightLimits& lim) {
  const double dt = 1e-3;
  RouteState prev = sampleRoute(r, 0.0, lim);
  for (double t = dt; t <= r.flight_time_s + dt; t += dt) {
    const RouteState s = sampleRoute(r, t, lim);
    ASSERT_LE(s.velocity.norm(), lim.vmax + 1e-9) << "t = " << t;
    ASSERT_LE(std::abs(s.velocity.norm() - prev.velocity.norm()) / dt, lim.amax + 1e-6) << "t = " << t;
    ASSERT_LE(std::abs(std::remainder(s.yaw - prev.yaw, 2 * M_PI)) / dt, lim.yaw_rate + 1e-6) << "t = " << t;
    ASSERT_LE((s.position - prev.position).norm(), lim.vmax * dt + 1e-9) << "t = " << t;
    prev = s;
  }
  EXPECT_NEAR(sampleRoute(r, r.flight_time_s, lim).velocity.norm(), 0.0, 1e-12) << "ends at rest";
  EXPECT_EQ(r.waypoints.back().speed, 0.0);
}

}  // namespace

TEST(FlyThrough, CollinearWaypointsFlyAsOneSegment) {
  const FlightLimits lim = flyThrough();
  const Route r = legRoute({{0, 0, 1}, {3, 0, 1}, {4, 0, 1}, {10, 0, 1}}, lim);
  EXPECT_NEAR(r.flight_time_s, segmentFlightTime(10.0, lim), 1e-9);
  EXPECT_NEAR(r.waypoints[2].speed, lim.vmax, 1e-12) << "straight on: no corner limit";
  EXPECT_NEAR(legFlightTime({{0, 0, 1}, {3, 0, 1}, {4, 0, 1}, {10, 0, 1}}, 0.0, 0.0, lim), r.flight_time_s, 1e-12);
  expectWithinLimits(r, lim);
}

TEST(FlyThrough, ACornerIsSlowerThanStraightOnAndFasterThanStopping) {
  const FlightLimits lim = flyThrough();
  const Path corner{{0, 0, 1}, {5, 0, 1}, {5, 5, 1}};
  const Route r = legRoute(corner, lim);
  // 90 deg: sin(theta / 2) = sqrt(1/2), r = d sin / (1 - sin), v = sqrt(amax r).
  const double sin_half = std::sqrt(0.5);
  const double v = std::sqrt(lim.amax * lim.corner_deviation_m * sin_half / (1.0 - sin_half));
  EXPECT_NEAR(v, 0.695, 1e-3);
  EXPECT_NEAR(r.waypoints[1].speed, v, 1e-12);
  EXPECT_NEAR(cornerSpeed(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), lim), v, 1e-12);
  EXPECT_GT(r.flight_time_s, segmentFlightTime(10.0, lim));
  EXPECT_LT(r.flight_time_s, restToRestTime(corner, lim) - 0.3);
  // Each half: from rest up to vmax, down to v at the corner (and back): 1 s + 1.5 m, then
  // (vmax^2 - v^2) / 2 amax of braking.
  const double brake_m = (lim.vmax * lim.vmax - v * v) / (2 * lim.amax), brake_s = (lim.vmax - v) / lim.amax;
  EXPECT_NEAR(r.waypoints[1].t, 1.0 + (5.0 - 1.0 - brake_m) / lim.vmax + brake_s, 1e-9);
  expectWithinLimits(r, lim);
  // A sharper corner allows less; a wider deviation more.
  EXPECT_LT(cornerSpeed({1, 0, 0}, {-1, 1, 0}, lim), v);
  FlightLimits wide = lim;
  wide.corner_deviation_m = 0.3;
  EXPECT_GT(cornerSpeed({1, 0, 0}, {0, 1, 0}, wide), v);
}

TEST(FlyThrough, AReversalAndATurnInPlaceStop) {
  const FlightLimits lim = flyThrough();
  const Path back{{0, 0, 1}, {5, 0, 1}, {0, 0, 1}};
  const Route r = legRoute(back, lim);
  EXPECT_EQ(cornerSpeed({1, 0, 0}, {-1, 0, 0}, lim), 0.0);
  EXPECT_EQ(r.waypoints[1].speed, 0.0);
  EXPECT_NEAR(r.flight_time_s, restToRestTime(back, lim), 1e-9);
  // A view turned in place at the end of one leg: the vehicle stops there before the next.
  Route views = legRoute({{0, 0, 1}, {5, 0, 1}}, lim);
  views.waypoints.back().nbv_rank = 1;
  appendTurnInPlace(views, M_PI, lim);
  appendLeg(views, {{5, 0, 1}, {10, 0, 1}}, 0.0, 2, lim);
  for (const Waypoint& w : views.waypoints) {
    if (w.position.x() == 5.0) {
      EXPECT_EQ(w.speed, 0.0);
    }
  }
  EXPECT_NEAR(views.flight_time_s, 2 * segmentFlightTime(5.0, lim) + M_PI / lim.yaw_rate, 1e-9);
  // Two legs straight on without a turn between: the NBV between them is flown through.
  Route through = legRoute({{0, 0, 1}, {5, 0, 1}}, lim);
  through.waypoints.back().nbv_rank = 1;
  appendLeg(through, {{5, 0, 1}, {10, 0, 1}}, 0.0, 2, lim);
  EXPECT_NEAR(through.flight_time_s, segmentFlightTime(10.0, lim), 1e-9);
  EXPECT_EQ(through.waypoints[1].nbv_rank, 1);
}

TEST(FlyThrough, AZigzagWithTurnsStaysWithinTheLimits) {
  FlightLimits lim = flyThrough();
  lim.vmax = 3.0;
  lim.amax = 1.5;
  lim.yaw_rate = 0.8;
  Route r = startRoute({0, 0, 1}, 0.0);
  appendLeg(r, {{0, 0, 1}, {8, 0, 1}, {8, 0.4, 3}, {2, 6, 3}, {3, 7, 3}}, 2.5, 1, lim);
  appendLeg(r, {{3, 7, 3}, {3.2, 7, 3}}, -2.5, 2, lim);  // short hop, long turn: turns in place
  appendSweepOnArrival(r, M_PI, lim);
  for (std::size_t i = 1; i < r.waypoints.size(); ++i) {
    const Waypoint &a = r.waypoints[i - 1], &b = r.waypoints[i];
    EXPECT_GE(b.t - a.t, (std::abs(std::remainder(b.yaw - b.sweep - a.yaw, 2 * M_PI)) + std::abs(b.sweep)) /
                             lim.yaw_rate - 1e-9)
        << "segment " << i << ": the turn fits its time";
  }
  EXPECT_GT(r.waypoints[1].speed, 0.0);
  expectWithinLimits(r, lim);
  FlightLimits stop = lim;
  stop.fly_through = false;
  Route old = startRoute({0, 0, 1}, 0.0);
  appendLeg(old, {{0, 0, 1}, {8, 0, 1}, {8, 0.4, 3}, {2, 6, 3}, {3, 7, 3}}, 2.5, 1, stop);
  EXPECT_LT(r.waypoints[4].t, old.flight_time_s) << "the first leg flown through is quicker";
}

// A segment whose turn takes longer than its translation is slowed to last as long.
TEST(FlyThrough, ASegmentIsSlowedToTurnAtTheYawRate) {
  const FlightLimits lim = flyThrough();
  Route r = startRoute({0, 0, 1}, 0.0);
  r.waypoints.push_back({{10, 0, 1}, 0.0, 0.0, std::nullopt});
  r.waypoints.push_back({{12, 0, 1}, 3.0, 0.0, std::nullopt});  // 3 rad over 2 m, 1 s at vmax
  r.waypoints.push_back({{22, 0, 1}, 3.0, 0.0, std::nullopt});
  ASSERT_TRUE(timeRoute(r, lim));
  EXPECT_NEAR(r.waypoints[2].t - r.waypoints[1].t, 3.0 / lim.yaw_rate, 1e-6);
  EXPECT_GT(r.waypoints[1].speed, 0.0) << "slowed, not stopped";
  expectWithinLimits(r, lim);
}

// fly_through false is the model before it, time for time.
TEST(FlyThrough, OffReproducesTheRestToRestTimes) {
  FlightLimits lim = flyThrough();
  lim.fly_through = false;
  const Path path{{0, 0, 1}, {8, 0, 1}, {8, 0.4, 3}, {2, 6, 3}};
  Route r = startRoute(path.front(), 0.0);
  appendLeg(r, path, 0.3, 1, lim);
  double t = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    t += segmentFlightTime((path[i] - path[i - 1]).norm(), lim);
    EXPECT_EQ(r.waypoints[i].t, t) << i;
    EXPECT_EQ(r.waypoints[i].speed, 0.0);
  }
  EXPECT_EQ(r.flight_time_s, t);
  EXPECT_EQ(legFlightTime(path, 0.0, 0.3, lim), t);
  EXPECT_EQ(legFlightTime({{0, 0, 0}, {0.1, 0, 0}}, 0.0, 3.0, lim), 3.0 / lim.yaw_rate) << "the turn outlasts the hop";
}

// The rest of a route flown on from mid-segment, joined to the next route at its end.
TEST(FlyThrough, ARouteContinuedFromMidFlightJoinsTheNext) {
  const FlightLimits lim = flyThrough();
  const Route first = legRoute({{0, 0, 1}, {10, 0, 1}}, lim);
  const Route next = legRoute({{10, 0, 1}, {20, 0, 1}, {20, 5, 1}}, lim);
  const double t = 3.0;  // cruising at vmax
  const RouteState now = sampleRoute(first, t, lim);
  ASSERT_NEAR(now.velocity.norm(), lim.vmax, 1e-9);
  const std::optional<Route> joined = continueRoute(first, t, 1, &next, lim);
  ASSERT_TRUE(joined);
  EXPECT_TRUE(joined->waypoints.front().position.isApprox(now.position, 1e-12));
  EXPECT_EQ(joined->waypoints.front().t, 0.0);
  EXPECT_NEAR(joined->waypoints.front().speed, lim.vmax, 1e-9);
  ASSERT_EQ(joined->waypoints.size(), 4u);
  EXPECT_NEAR(joined->waypoints[1].speed, lim.vmax, 1e-9) << "the old end, straight on, is flown through";
  EXPECT_NEAR(joined->length_m, 5.0 + 10.0 + 5.0, 1e-9);
  // The same as the one route from the start, less the 3 s flown.
  const Route whole = legRoute({{0, 0, 1}, {20, 0, 1}, {20, 5, 1}}, lim);
  EXPECT_NEAR(joined->flight_time_s, whole.flight_time_s - t, 1e-9);
  expectWithinLimits(*joined, lim);
  // Cut short: at full speed 0.5 m before a waypoint it cannot stop there (it needs 1 m).
  const Route long_one = legRoute({{0, 0, 1}, {10, 0, 1}, {20, 0, 1}}, lim);
  const double near_mid = 1.0 + (10.0 - 1.0 - 0.5) / lim.vmax;
  EXPECT_FALSE(continueRoute(long_one, near_mid, 1, nullptr, lim));
  const std::optional<Route> stop_early = continueRoute(long_one, 2.0, 1, nullptr, lim);
  ASSERT_TRUE(stop_early);
  EXPECT_EQ(stop_early->waypoints.back().speed, 0.0);
  EXPECT_TRUE(stop_early->waypoints.back().position.isApprox(Eigen::Vector3d(10, 0, 1)));
}

// The speed profile both the planner and the simulated vehicle fly: a dip below both end speeds
// when given more time, the ends and the length kept, never above the limits.
TEST(SpeedProfile, LastsTheTimeAskedWithinTheLimits) {
  const kinematics::AxisLimits lim{2.0, 2.0};
  const kinematics::SpeedProfile fast = kinematics::SpeedProfile::fastest(10.0, 2.0, 2.0, lim);
  EXPECT_NEAR(fast.duration(), 5.0, 1e-12) << "cruising at vmax";
  for (const double asked : {5.0, 6.0, 8.0, 30.0}) {
    const kinematics::SpeedProfile p = kinematics::SpeedProfile::lasting(10.0, 2.0, 2.0, asked, lim);
    EXPECT_NEAR(p.duration(), asked, 1e-6) << asked;
    EXPECT_NEAR(p.at(asked).distance, 10.0, 1e-9);
    EXPECT_NEAR(p.at(asked).speed, 2.0, 1e-9);
    double last = 0.0, last_speed = 2.0;
    for (int i = 1; i <= 1000; ++i) {
      const kinematics::ProfileState s = p.at(asked * i / 1000);
      ASSERT_GE(s.distance, last - 1e-12);
      ASSERT_LE(s.speed, lim.vmax + 1e-12);
      ASSERT_LE(std::abs(s.speed - last_speed) / (asked / 1000), lim.amax + 1e-6);
      last = s.distance;
      last_speed = s.speed;
    }
  }
  // 1 m at 2 m/s at both ends: the slowest dip there is (braking and speeding up fill the metre)
  // is quicker than 3 s, so that is what comes back.
  const kinematics::SpeedProfile dip = kinematics::SpeedProfile::lasting(1.0, 2.0, 2.0, 3.0, lim);
  EXPECT_LT(dip.duration(), 3.0);
  EXPECT_NEAR(dip.cruiseSpeed(), std::sqrt(4.0 - 2.0), 1e-12);
  EXPECT_NEAR(kinematics::SpeedProfile::slowestReachable(1.0, 2.0, lim), 0.0, 1e-12) << "brakes to rest in 1 m";
  EXPECT_NEAR(kinematics::SpeedProfile::fastestReachable(1.0, 0.0, lim), 2.0, 1e-12);
}
