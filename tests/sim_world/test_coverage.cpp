// Surface and volumetric coverage against ground truth.
#include <gtest/gtest.h>

#include "sim_world/coverage.hpp"
#include "sim_world/vehicle.hpp"

using namespace sim_world;
using Eigen::Vector3d;

namespace {

World cubeOnGround() {
  TriangleMesh m = makeHeightfield(-10, -10, 10, 10, 4, 4, [](double, double) { return 0.0; });
  m.append(makeBox({Vector3d(-2, -2, 0), Vector3d(2, 2, 4)}));
  return World::fromMesh("cube", m, Eigen::AlignedBox3d(Vector3d(-10, -10, 0), Vector3d(10, 10, 8)));
}

}  // namespace

TEST(Coverage, ZeroForNothingOneForAllSamplesAndInBetween) {
  const World w = cubeOnGround();
  Coverage c(w, {5.0, 0.2, 0.5, 1});
  EXPECT_EQ(c.surface(), 0.0);
  c.observe(std::vector<Vector3d>{Vector3d(50, 50, 50)});
  EXPECT_EQ(c.surface(), 0.0) << "a point far from all surface covers nothing";
  std::vector<Vector3d> half;
  for (const auto& s : c.samples())
    if (s.x() < 0) half.push_back(s);
  c.observe(half);
  EXPECT_NEAR(c.surface(), static_cast<double>(half.size()) / c.samples().size(), 0.02);
  c.observe(c.samples());
  EXPECT_EQ(c.surface(), 1.0);
  c.reset();
  EXPECT_EQ(c.surface(), 0.0);
  // Points offset by less than tau cover; by more, do not.
  std::vector<Vector3d> near, far;
  for (const auto& s : c.samples()) {
    near.push_back(s + Vector3d(0.19, 0, 0));
    far.push_back(s + Vector3d(0, 0, 0.21));
  }
  Coverage d(w, {5.0, 0.2, 0.5, 1});
  d.observe(near);
  EXPECT_EQ(d.surface(), 1.0);
  d.reset();
  d.observe(std::vector<Vector3d>{far.front()});
  EXPECT_LT(d.coveredCount(), 10u);
}

TEST(Coverage, VolumetricCountsFreeAndSurfaceVoxelsNotBuriedOnes) {
  const World w = cubeOnGround();
  const Coverage c(w, {5.0, 0.2, 0.5, 1});
  EXPECT_EQ(c.volumetric([](const Vector3d&) { return false; }), 0.0);
  EXPECT_EQ(c.volumetric([](const Vector3d&) { return true; }), 1.0);
  const auto& v = c.voxelCentres();
  auto has = [&](const Vector3d& p) {
    return std::any_of(v.begin(), v.end(), [&](const Vector3d& q) { return (q - p).norm() < 1e-9; });
  };
  EXPECT_TRUE(has(Vector3d(5.25, 5.25, 3.25))) << "free air";
  EXPECT_TRUE(has(Vector3d(1.75, 0.25, 3.75))) << "holds the cube's top";
  EXPECT_FALSE(has(Vector3d(0.25, 0.25, 2.25))) << "deep inside the cube";
  // The cube fills 8 x 8 x 8 voxels on the box floor; all but its shell (sides and top) are buried.
  const std::size_t total = 40 * 40 * 16, buried = 6 * 6 * 7;
  EXPECT_EQ(v.size(), total - buried);
  const double upper = c.volumetric([](const Vector3d& p) { return p.z() > 4.0; });
  EXPECT_NEAR(upper, 0.5 * 16 * 1600 / v.size(), 0.01);
}

TEST(Coverage, GrowsAsTheScannerFliesOver) {
  const World w = cubeOnGround();
  Coverage c(w, {5.0, 0.2, 0.5, 1});
  const Trajectory t = Vehicle().fly({Vector3d(-9, 0, 7), 0.0, 0.0}, {{Vector3d(9, 0, 7), 0.0, 0.0}});
  Hokuyo2DParams hp;
  hp.noise = {0.01, 0.0};
  const Hokuyo2D s(hp);
  std::mt19937 rng(1);
  double last = 0.0;
  for (const Pose& p : t.sample(s.rateHz() / 4)) {  // every 4th sweep: lines 30 cm apart
    c.observe(s.scan(w, t, p.t, rng));
    EXPECT_GE(c.surface(), last);
    last = c.surface();
  }
  EXPECT_GT(last, 0.6) << "a pass at 7 m over a 20 m square sees most of it";
  EXPECT_LT(last, 1.0) << "the cube's far sides stay hidden from a pass over its middle";
}
