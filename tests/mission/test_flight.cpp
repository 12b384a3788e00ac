// Flight alone: the simulated vehicle of the closed loop flying timed routes in a small
// world, its sensor scanning on the way, and what it records.
#include <gtest/gtest.h>

#include <cmath>

#include "mission/flight.hpp"
#include "mission/world_loading.hpp"
#include "planning/trajectory.hpp"
#include "small_world.hpp"

namespace {

using Eigen::AlignedBox3d;
using Eigen::Vector3d;
using mission_test::blockWorld;

/// A Flight and what it writes into: the map, the fused cloud, the result.
struct Rig {
  explicit Rig(config::MissionConfig c = mission_test::lightConfig())
      : config(std::move(c)),
        world(blockWorld()),
        start(mission::checkedStart(world, config)),
        map(config.map),
        cloud(config.map),
        flight(config, world, start, map, cloud, result, progress, /*keep_frontiers=*/false) {}

  planning::Route lineTo(const Vector3d& to) const {
    return mission::straightRoute(flight.pose(), to, config.planning.limits);
  }

  config::MissionConfig config;
  sim_world::World world;
  sim_world::Start start;
  mapping::OccupancyMap map;
  mapping::FusedCloud cloud;
  mission::MissionResult result;
  mission::MissionProgress progress;
  mission::Flight flight;
};

}  // namespace

TEST(Flight, StandsOnTheGroundAtHomeUntilItFlies) {
  Rig rig;
  const double lift = rig.config.vehicle.boundingRadius() + sim_world::kGroundClearance;
  EXPECT_TRUE(rig.flight.pose().position.isApprox(Vector3d(-9, -9, lift)));
  EXPECT_EQ(rig.flight.t(), 0.0);
  ASSERT_EQ(rig.result.trajectory.size(), 1u);
  EXPECT_EQ(rig.result.coverage.last().t, 0.0);
}

TEST(Flight, ClimbsAlongItsTimedRouteScanningOnTheWay) {
  Rig rig;
  const Vector3d start = rig.flight.pose().position, top = start + Vector3d(0, 0, 8);
  const planning::Route climb = rig.lineTo(top);
  ASSERT_TRUE(rig.flight.fly(climb, "take-off", /*revalidate=*/false));
  EXPECT_LT((rig.flight.pose().position - top).norm(), 1e-6);
  EXPECT_NEAR(rig.flight.t(), climb.waypoints.back().t, 1e-6);
  EXPECT_NEAR(rig.result.path_length_m, 8.0, 0.05);
  EXPECT_NEAR(rig.result.time_s.at("take-off"), rig.flight.t(), 1e-9);
  // The downward fan saw the ground on the way: the map knows it, the cloud holds it, and
  // the coverage meter counted some of it.
  EXPECT_TRUE(rig.map.isKnown(Vector3d(-9, -9, -0.1)));
  EXPECT_GT(rig.cloud.size(), 0u);
  EXPECT_GT(rig.result.coverage.last().surface, 0.0);
  EXPECT_TRUE(rig.result.collisions.empty());
}

TEST(Flight, AContactWithTheGroundTruthIsRecordedOncePerTouchWithItsPhase) {
  Rig rig;
  ASSERT_TRUE(rig.flight.fly(rig.lineTo(Vector3d(-9, -9, 3)), "take-off", false));
  ASSERT_TRUE(rig.flight.fly(rig.lineTo(Vector3d(-9, 0, 3)), "take-off", false));
  // Straight through the block (not re-validated) and out beside it: one touch, from entering
  // to leaving it.
  ASSERT_TRUE(rig.flight.fly(rig.lineTo(Vector3d(10, 0, 3)), "flying", false));
  ASSERT_TRUE(rig.flight.fly(rig.lineTo(Vector3d(10, -9, 3)), "flying", false));
  ASSERT_EQ(rig.result.collisions.size(), 1u);
  const mission::Contact& c = rig.result.collisions.front();
  EXPECT_EQ(c.phase, "flying");
  EXPECT_GT(c.position.x(), 1.0);
  EXPECT_LT(c.position.x(), 2.0);  // where the sphere first reaches the block's face at x = 2
}

TEST(Flight, ARouteTheMapCallsBlockedIsNotFlown) {
  // The same route twice, unknown space counting as free around the vehicle: flown where the
  // map knows nothing in the way, refused at its start where it knows a wall across it.
  for (const bool wall_known : {false, true}) {
    Rig rig;
    ASSERT_TRUE(rig.flight.fly(rig.lineTo(Vector3d(-9, -9, 3)), "take-off", false));
    rig.flight.collision().setFreeBubble(rig.flight.pose().position, 40.0);
    if (wall_known) {  // hits on a plane at x = -5, seen from x = -9
      mapping::Scan wall;
      for (double y = -12; y <= -6; y += 0.1)
        for (double z = 0; z <= 6; z += 0.1) {
          wall.hits.emplace_back(-5, y, z);
          wall.hit_origins.emplace_back(-9, y, z);
        }
      rig.map.insertScan(wall);
      rig.flight.collision().sync();
    }
    const double t0 = rig.flight.t();
    const bool flown = rig.flight.fly(rig.lineTo(Vector3d(0, -9, 3)), "flying");
    EXPECT_EQ(flown, !wall_known);
    if (wall_known) {
      EXPECT_NEAR(rig.flight.t(), t0, 1e-9);  // checked at its start: not a step taken
      EXPECT_LT(rig.flight.pose().position.x(), -8.9);
    }
    EXPECT_TRUE(rig.result.collisions.empty());
  }
}

TEST(Flight, TheTurnBackRuleStopsTheRouteAtTheCheckWhereItFires) {
  Rig rig;
  ASSERT_TRUE(rig.flight.fly(rig.lineTo(Vector3d(-9, -9, 8)), "take-off", false));
  // Unknown space counts as free around here, so that only the rule can stop the route.
  rig.flight.collision().setFreeBubble(rig.flight.pose().position, 40.0);
  const double stop_at = rig.flight.t() + 2.0;
  rig.flight.setTurnBack([&](const Vector3d&, double t) { return t >= stop_at; });
  EXPECT_FALSE(rig.flight.fly(rig.lineTo(Vector3d(-9, 9, 8)), "flying", /*revalidate=*/true));
  EXPECT_GE(rig.flight.t(), stop_at);
  EXPECT_LE(rig.flight.t(), stop_at + rig.config.loop.revalidate_interval_s + 1e-6);
  EXPECT_LT(rig.flight.pose().position.y(), 9.0 - 1.0);
}

// A replan asked on a joined route does not cut it at the junction: the route past it was
// planned from there a moment ago, and stopping there is what the join was to spare.
TEST(Flight, AJoinedRouteIsNotCutAtItsJunctionForAReplan) {
  config::MissionConfig c = mission_test::lightConfig();
  c.planning.limits.fly_through = true;
  Rig rig(c);
  ASSERT_TRUE(rig.flight.fly(rig.lineTo(Vector3d(-9, -9, 8)), "take-off", false));
  rig.flight.collision().setFreeBubble(rig.flight.pose().position, 40.0);
  const Vector3d junction(-9, 0, 8), end(-9, 9, 8);
  mission::Flight::RoundAhead ahead;
  ahead.lead_s = 1.0;
  ahead.start = [&](const mission::VehicleState& at) { return at.t - 1.0; };  // ready at once
  ASSERT_TRUE(rig.flight.fly(rig.lineTo(junction), "flying", /*revalidate=*/true, &ahead));
  ASSERT_TRUE(rig.flight.moving());
  rig.flight.setReplanDue([](const mission::VehicleState&, double) { return true; });
  sim_world::Pose from_junction = rig.flight.pose();
  from_junction.position = junction;
  ASSERT_TRUE(rig.flight.fly(mission::straightRoute(from_junction, end, rig.config.planning.limits), "flying"));
  EXPECT_EQ(rig.result.route_joins, 1);
  EXPECT_EQ(rig.result.replans_asked, 0);
  EXPECT_LT((rig.flight.pose().position - end).norm(), 1e-6);
  EXPECT_TRUE(rig.result.collisions.empty());
}

TEST(Flight, HoverScansInPlaceForItsTime) {
  Rig rig;
  ASSERT_TRUE(rig.flight.fly(rig.lineTo(Vector3d(-9, -9, 8)), "take-off", false));
  const Vector3d here = rig.flight.pose().position;
  const double t0 = rig.flight.t();
  const std::size_t points = rig.cloud.size();
  rig.flight.hover(3.0, "waiting for rounds");
  EXPECT_NEAR(rig.flight.t(), t0 + 3.0, 1e-9);
  EXPECT_LT((rig.flight.pose().position - here).norm(), 1e-9);
  EXPECT_NEAR(rig.result.time_s.at("waiting for rounds"), 3.0, 1e-9);
  EXPECT_GT(rig.cloud.size(), points);  // it kept scanning
  rig.flight.hover(0.0, "waiting for rounds");
  EXPECT_NEAR(rig.flight.t(), t0 + 3.0, 1e-9);
}
