// A start that is never in collision: a home in a wall moves to free space or is refused, the
// climb stays under a ceiling, the free bubble holds no surface, and a file world's default
// home is a free spot on the ground, not the top of a wall.
#include <gtest/gtest.h>

#include "../support/stl_fixtures.hpp"
#include "sim_world/start.hpp"

using sim_world::StartParams;
using sim_world::World;
using Eigen::AlignedBox3d;
using Eigen::Vector3d;

namespace {

/// A 10 x 10 m room, 3 m high inside (floor, ceiling, walls: closed slabs), with a 0.4 m thick
/// wall across it at x = 5 and a pillar.
World room() {
  sim_world::TriangleMesh m = sim_world::makeBox(AlignedBox3d(Vector3d(-1, -1, -0.3), Vector3d(11, 11, 0)));
  m.append(sim_world::makeBox(AlignedBox3d(Vector3d(-1, -1, 3), Vector3d(11, 11, 3.3))));
  m.append(sim_world::makeBox(AlignedBox3d(Vector3d(4.8, 0, 0), Vector3d(5.2, 7, 3))));
  m.append(sim_world::makeBox(AlignedBox3d(Vector3d(7.5, 7.5, 0), Vector3d(8, 8, 3))));
  return World::fromMesh("room", m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(10, 10, 3)), Vector3d(2, 2, 0));
}

StartParams indoorVehicle() {
  StartParams p;
  p.vehicle_radius_m = 0.2;
  p.safety_margin_m = 0.15;
  return p;
}

}  // namespace

TEST(Start, AFreeHomeIsKeptAndTheClimbEndsHalfwayToTheCeiling) {
  const sim_world::Start s = sim_world::freeStart(room(), Vector3d(2, 2, 0), indoorVehicle());
  EXPECT_EQ(s.moved_m, 0.0);
  EXPECT_TRUE(s.home.isApprox(Vector3d(2, 2, 0)));
  EXPECT_NEAR(s.lift_off.z(), 0.2 + sim_world::kGroundClearance, 1e-12);
  EXPECT_NEAR(s.climb_top.z(), 1.5, 1e-6) << "halfway between the floor and the ceiling at 3 m, not 25 m up";
  EXPECT_NEAR(s.climb_top_bubble_m, 1.5, 1e-6) << "the bubble is as wide as the room is free";
  EXPECT_LE(s.lift_off_bubble_m, s.lift_off.z() + 1e-6) << "no floor inside the bubble";
  // Outdoors (no ceiling) the climb is capped by the box top alone.
  sim_world::TriangleMesh ground = sim_world::makeBox(AlignedBox3d(Vector3d(-1, -1, -1), Vector3d(11, 11, 0)));
  const World open = World::fromMesh("open", ground, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(10, 10, 12)));
  const sim_world::Start o = sim_world::freeStart(open, Vector3d(2, 2, 0), indoorVehicle());
  EXPECT_NEAR(o.climb_top.z(), 12 - 0.35, 1e-9);
  EXPECT_NEAR(o.climb_top_bubble_m, 1.5, 1e-9);
}

TEST(Start, AHomeInsideAWallMovesToTheNearestFreeStart) {
  const World w = room();
  const Vector3d in_wall(5.0, 3.0, 0.0);
  ASSERT_TRUE(sim_world::whyNotFree(w, in_wall, indoorVehicle()).has_value());
  const sim_world::Start s = sim_world::freeStart(w, in_wall, indoorVehicle());
  // The nearest position on the 0.25 m grid with the radius and margin (0.35 m) from the
  // wall's faces at x = 4.8 and 5.2: 0.75 m to either side, on the floor.
  EXPECT_NEAR(s.moved_m, 0.75, 1e-9);
  EXPECT_NEAR(std::abs(s.home.x() - 5.0), 0.75, 1e-9);
  EXPECT_NEAR(s.home.z(), 0.0, 1e-6);
  EXPECT_FALSE(w.collides(s.lift_off, 0.2));
  EXPECT_FALSE(w.insideSolid(s.lift_off));
  for (double z = s.lift_off.z() + 0.15; z <= s.climb_top.z(); z += 0.05)
    EXPECT_FALSE(w.collides(Vector3d(s.lift_off.x(), s.lift_off.y(), z), 0.35)) << z;
  EXPECT_FALSE(w.collides(s.climb_top, s.climb_top_bubble_m - 1e-3)) << "no surface inside the free bubble";
}

TEST(Start, AHomeWithNoFreeStartWithinReachIsRefusedByItsPosition) {
  StartParams p = indoorVehicle();
  p.search_radius_m = 0.0;
  try {
    sim_world::freeStart(room(), Vector3d(5.0, 3.0, 0.0), p);
    FAIL() << "a home inside a wall was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("(5, 3, 0)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("inside a solid"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no free start within 0 m"), std::string::npos) << msg;
  }
  // Too low a room for the vehicle: no start anywhere in it.
  sim_world::TriangleMesh m = sim_world::makeBox(AlignedBox3d(Vector3d(-1, -1, -0.3), Vector3d(5, 5, 0)));
  m.append(sim_world::makeBox(AlignedBox3d(Vector3d(-1, -1, 0.6), Vector3d(5, 5, 0.9))));
  const World crawl = World::fromMesh("crawl", m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(4, 4, 0.6)), Vector3d(2, 2, 0));
  EXPECT_THROW(sim_world::freeStart(crawl, Vector3d(2, 2, 0), indoorVehicle()), std::invalid_argument);
}

TEST(Start, AFileWorldsDefaultHomeIsOnTheGroundNotOnAWall) {
  // The maze's corner (min + 4 m... a quarter of the box) lies on the wall at x = 3; the first
  // surface below the box top there is the wall's top edge, 2.5 m up.
  const World maze = World::fromMesh("maze", nbv_test::serpentineMaze(),
                                     AlignedBox3d(Vector3d(0, 0, 0), Vector3d(12, 9, 2.5)), std::nullopt,
                                     /*solid_interiors=*/false);
  const Vector3d home = maze.homePosition();
  EXPECT_NEAR(home.z(), 0.0, 1e-9) << "on the box floor (the maze has none), at " << home.transpose();
  EXPECT_FALSE(sim_world::whyNotFree(maze, home, StartParams{}).has_value());
  EXPECT_GT(std::abs(home.x() - 3.0), 0.5 + 0.3) << "clear of the wall";
}

TEST(Start, SingleSidedWallsCollideOnlyAtTheirSurface) {
  const World maze = World::fromMesh("maze", nbv_test::serpentineMaze(),
                                     AlignedBox3d(Vector3d(0, 0, 0), Vector3d(12, 9, 2.5)), std::nullopt, false);
  EXPECT_FALSE(maze.hasSolidInteriors());
  EXPECT_FALSE(maze.collides(Vector3d(1.5, 4.5, 1.2), 0.5)) << "in a corridor";
  EXPECT_TRUE(maze.collides(Vector3d(3.1, 3.0, 1.2), 0.2)) << "touching the wall from either side";
  EXPECT_TRUE(maze.collides(Vector3d(2.9, 3.0, 1.2), 0.2));
  EXPECT_FALSE(maze.insideSolid(Vector3d(3.0, 7.5, 1.2))) << "past the wall's end, no inside";
}
