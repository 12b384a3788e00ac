// Which ground-truth surface a vehicle could ever see: sealed cavities, sensor range and the
// sensor's upward limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim_world/coverage.hpp"
#include "sim_world/observability.hpp"

using namespace sim_world;
using Eigen::Vector3d;

namespace {

const Eigen::AlignedBox3d kBox(Vector3d(-10, -10, 0), Vector3d(10, 10, 10));
const Eigen::AlignedBox3d kCavity(Vector3d(-2, -2, 1), Vector3d(2, 2, 3));
const Eigen::AlignedBox3d kSlab(Vector3d(4, -6, 6), Vector3d(8, 6, 6.5));
const Vector3d kStart(-8, -8, 5);

/// Flat ground; a hollow block (a sealed cavity inside it: faces turned inwards); a slab
/// floating above the ground, its underside seen only by looking up.
World hollowBlockAndSlab() {
  TriangleMesh m = makeHeightfield(-10, -10, 10, 10, 4, 4, [](double, double) { return 0.0; });
  m.append(makeBox({Vector3d(-3, -3, 0.01), Vector3d(3, 3, 4)}));
  TriangleMesh cavity = makeBox(kCavity);
  for (auto& t : cavity.triangles) std::swap(t[1], t[2]);
  m.append(cavity);
  m.append(makeBox(kSlab));
  return World::fromMesh("hollow", m, kBox);
}

struct Split {
  std::size_t in_cavity = 0, seen_in_cavity = 0, outside = 0, seen_outside = 0;
  std::size_t under_slab = 0, seen_under_slab = 0;
};

Split split(const std::vector<Vector3d>& samples, const std::vector<std::uint32_t>& seen) {
  std::vector<char> is_seen(samples.size(), 0);
  for (auto s : seen) is_seen[s] = 1;
  Split out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const bool cavity = kCavity.contains(samples[i]);
    (cavity ? out.in_cavity : out.outside) += 1;
    (cavity ? out.seen_in_cavity : out.seen_outside) += is_seen[i];
    if (std::abs(samples[i].z() - kSlab.min().z()) < 1e-6) {
      ++out.under_slab;
      out.seen_under_slab += is_seen[i];
    }
  }
  return out;
}

}  // namespace

TEST(Observability, SeesEverythingOutsideTheSealedCavityAndNothingInIt) {
  const World world = hollowBlockAndSlab();
  const Coverage coverage(world, {10.0, 0.2, 0.5, 1});
  const Split s = split(coverage.samples(), observableSamples(world, coverage.samples(), kStart));
  ASSERT_GT(s.in_cavity, 300u);  // 64 m^2 of cavity walls
  EXPECT_EQ(s.seen_in_cavity, 0u);
  EXPECT_GT(s.seen_outside, 0.99 * s.outside);
  EXPECT_GT(s.seen_under_slab, 0.95 * s.under_slab);
}

TEST(Observability, NothingBeyondTheSensorsRange) {
  const World world = hollowBlockAndSlab();
  const Coverage coverage(world, {2.0, 0.2, 0.5, 1});
  ObservabilityParams p;
  p.max_range_m = 0.5;  // the nearest reachable cube is 0.8 - 0.25 m from any surface
  EXPECT_TRUE(observableSamples(world, coverage.samples(), kStart, p).empty());
}

TEST(Observability, AnUndersideNeedsASensorThatLooksUp) {
  const World world = hollowBlockAndSlab();
  const Coverage coverage(world, {10.0, 0.2, 0.5, 1});
  ObservabilityParams p;
  p.max_elevation_deg = -10.0;
  const Split s = split(coverage.samples(), observableSamples(world, coverage.samples(), kStart, p));
  ASSERT_GT(s.under_slab, 300u);
  EXPECT_LT(s.seen_under_slab, 0.01 * s.under_slab);  // on its very edges only
  EXPECT_GT(s.seen_outside - s.seen_under_slab, 0.9 * (s.outside - s.under_slab));
}

TEST(Observability, RejectsAStartWithoutRoomAndBadParams) {
  const World world = hollowBlockAndSlab();
  const std::vector<Vector3d> samples{Vector3d(0, 0, 4)};
  EXPECT_THROW(observableSamples(world, samples, Vector3d(0, 0, 0.5)), std::invalid_argument);  // inside the block
  EXPECT_THROW(observableSamples(world, samples, Vector3d(0, 0, 4.2)), std::invalid_argument); // on the roof
  EXPECT_THROW(observableSamples(world, samples, Vector3d(0, 0, 20)), std::invalid_argument);  // above the box
  ObservabilityParams p;
  p.rays_per_sample = 0;
  EXPECT_THROW(observableSamples(world, samples, kStart, p), std::invalid_argument);
  p = {};
  p.max_elevation_deg = 120.0;
  EXPECT_THROW(observableSamples(world, samples, kStart, p), std::invalid_argument);
  p = {};
  p.voxel_size_m = 2.0 * p.clearance_m;  // a step of the fill could pass through a thin wall
  EXPECT_THROW(observableSamples(world, samples, kStart, p), std::invalid_argument);
}
