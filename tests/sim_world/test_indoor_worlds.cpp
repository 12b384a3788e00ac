// The indoor worlds: built to their benchmark boxes, seeded, closed in by floor, ceiling and
// walls, with a free start under the ceiling, and every room reachable through its doors.
#include <gtest/gtest.h>

#include "sim_world/coverage.hpp"
#include "sim_world/observability.hpp"
#include "sim_world/start.hpp"

using sim_world::World;
using Eigen::Vector3d;

namespace {

/// The indoor vehicle of bench/explore_indoor.yaml.
sim_world::StartParams indoorVehicle() {
  sim_world::StartParams p;
  p.vehicle_radius_m = 0.2;
  p.safety_margin_m = 0.15;
  return p;
}

struct Scene {
  const char* name;
  Vector3d size;
};

}  // namespace

class IndoorWorld : public ::testing::TestWithParam<Scene> {};

TEST_P(IndoorWorld, HasItsBenchmarkBoxAndIsDeterministicPerSeed) {
  const World a = World::procedural(GetParam().name, 4), b = World::procedural(GetParam().name, 4);
  EXPECT_TRUE(a.box().min().isZero());
  EXPECT_TRUE(a.box().sizes().isApprox(GetParam().size));
  EXPECT_TRUE(a.hasSolidInteriors());
  EXPECT_EQ(a.mesh().vertices, b.mesh().vertices);
  EXPECT_NE(a.mesh().vertices, World::procedural(GetParam().name, 5).mesh().vertices);
}

TEST_P(IndoorWorld, IsClosedInAndStartsUnderItsCeiling) {
  const World w = World::procedural(GetParam().name, 2);
  const Eigen::AlignedBox3d& box = w.box();
  // Every ray from inside meets a surface within the box's diagonal: no way out.
  const Vector3d inside = w.homePosition() + Vector3d(0, 0, 1.0);
  for (int i = 0; i < 64; ++i) {
    const double az = 2 * M_PI * i / 64, el = (i % 8 - 3.5) * M_PI / 8;
    const Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    EXPECT_TRUE(w.raycast(inside, d, box.sizes().norm() + 1)) << d.transpose();
  }
  const sim_world::Start s = sim_world::freeStart(w, w.homePosition(), indoorVehicle());
  EXPECT_EQ(s.moved_m, 0.0) << "the home is free";
  EXPECT_LT(s.climb_top.z(), 2.0) << "the climb stays in the ground storey";
  EXPECT_GE(s.climb_top_bubble_m, 0.35 + 0.5) << "room to leave the bubble";
}

TEST_P(IndoorWorld, EveryRoomIsReachableThroughItsDoors) {
  // The indoor vehicle reaches and its camera sees nearly all of the surface.
  const World w = World::procedural(GetParam().name, 3);
  sim_world::CoverageParams cp;
  cp.samples_per_m2 = 2.0;
  const sim_world::Coverage coverage(w, cp);
  sim_world::ObservabilityParams op;
  op.clearance_m = 0.35;
  op.voxel_size_m = 0.25;
  op.max_range_m = 4.5;
  op.max_elevation_deg = 30.0;
  op.rays_per_sample = 64;
  const sim_world::Start s = sim_world::freeStart(w, w.homePosition(), indoorVehicle());
  const auto seen = sim_world::observableSamples(w, coverage.samples(), s.climb_top, op);
  EXPECT_GT(static_cast<double>(seen.size()) / coverage.samples().size(), 0.9);
}

INSTANTIATE_TEST_SUITE_P(Catalog, IndoorWorld,
                         ::testing::Values(Scene{"office", Vector3d(15, 30, 2)}, Scene{"duplex", Vector3d(20, 20, 4)}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(IndoorWorlds, TheDuplexHasTwoStoreysJoinedByAnAtrium) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const World w = World::procedural("duplex", seed);
    int open = 0, floored = 0;  // columns through the slab, columns with it
    for (double x = 0.25; x < 20; x += 0.5)
      for (double y = 0.25; y < 20; y += 0.5) {
        const auto down = w.raycast(Vector3d(x, y, 3.95), -Vector3d::UnitZ(), 4.0);
        if (down && *down > 3.5) ++open;
        if (down && std::abs(*down - (3.95 - 2.1)) < 1e-6) ++floored;
      }
    EXPECT_GT(open, 40) << "seed " << seed << ": an atrium of 4 x 5 m";
    EXPECT_GT(floored, 800) << "seed " << seed << ": an upper storey";
  }
}
