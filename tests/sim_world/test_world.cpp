// Ray casting, crossings, clearance and sampling against geometry with closed-form answers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim_world/world.hpp"

using sim_world::World;
using Eigen::Vector3d;

namespace {

constexpr double kMm = 1e-3;

World planeWorld() {
  sim_world::TriangleMesh m;
  m.vertices = {{-1000, -1000, 0}, {1000, -1000, 0}, {1000, 1000, 0}, {-1000, 1000, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return World::fromMesh("plane", m, Eigen::AlignedBox3d(Vector3d(-100, -100, 0), Vector3d(100, 100, 20)));
}

Vector3d randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Vector3d(g(rng), g(rng), g(rng)).normalized();
}

/// Slab-method entry distance of a ray into an axis-aligned box (closed form), if it enters.
std::optional<double> slab(const Eigen::AlignedBox3d& b, const Vector3d& o, const Vector3d& d) {
  double t0 = 0, t1 = 1e9;
  for (int k = 0; k < 3; ++k) {
    const double a = (b.min()[k] - o[k]) / d[k], c = (b.max()[k] - o[k]) / d[k];
    t0 = std::max(t0, std::min(a, c));
    t1 = std::min(t1, std::max(a, c));
  }
  if (t0 > t1) return std::nullopt;
  return t0;
}

}  // namespace

TEST(Raycast, PlaneMatchesClosedFormWithin1mm) {
  const World w = planeWorld();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-20, 20), h(0.5, 30);
  for (int i = 0; i < 500; ++i) {
    const Vector3d o(u(rng), u(rng), h(rng));
    Vector3d d = randomUnit(rng);
    d.z() = -std::abs(d.z()) - 0.2;
    d.normalize();
    const auto r = w.raycast(o, d, 500.0);
    ASSERT_TRUE(r) << i;
    EXPECT_NEAR(*r, -o.z() / d.z(), kMm) << i;
    EXPECT_FALSE(w.raycast(o, -d, 500.0)) << "rays going up miss the plane";
    EXPECT_FALSE(w.raycast(o, d, 0.99 * (-o.z() / d.z()))) << "beyond max range is no hit";
  }
}

TEST(Raycast, SphereMatchesClosedFormWithin1mm) {
  const Vector3d c(3, -2, 5);
  const double radius = 1.0;
  const World w = World::fromMesh("sphere", sim_world::makeEllipsoid(c, Vector3d::Constant(radius), 5));
  std::mt19937 rng(2);
  for (int i = 0; i < 500; ++i) {
    const Vector3d o = c + (4.0 + 10.0 * std::uniform_real_distribution<double>()(rng)) * randomUnit(rng);
    // Aim at a point within 0.8 r of the centre, across the line of sight.
    Vector3d off = randomUnit(rng);
    const Vector3d to_c = (c - o).normalized();
    off = (off - off.dot(to_c) * to_c).normalized() * 0.8 * radius *
          std::uniform_real_distribution<double>()(rng);
    const Vector3d d = (c + off - o).normalized();
    const double b = d.dot(o - c), q = (o - c).squaredNorm() - radius * radius;
    const double expected = -b - std::sqrt(b * b - q);
    const auto r = w.raycast(o, d, 100.0);
    ASSERT_TRUE(r) << i;
    EXPECT_NEAR(*r, expected, kMm) << i;
  }
}

TEST(Raycast, BoxMatchesClosedFormWithin1mm) {
  const Eigen::AlignedBox3d b(Vector3d(-1, 2, 0.5), Vector3d(3, 4.5, 6));
  const World w = World::fromMesh("box", sim_world::makeBox(b));
  std::mt19937 rng(3);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d o = b.center() + 8.0 * randomUnit(rng);
    const Vector3d d = (b.sample() - o).normalized();
    const auto expected = slab(b, o, d);
    const auto r = w.raycast(o, d, 100.0);
    ASSERT_EQ(expected.has_value(), r.has_value()) << i;
    if (r) {
      ++hits;
      EXPECT_NEAR(*r, *expected, kMm) << i;
    }
  }
  EXPECT_GT(hits, 1900);
}

TEST(Raycast, BatchOnTwoThreadsEqualsSingleRays) {
  const World w = World::procedural("urban", 1);
  std::mt19937 rng(4);
  std::vector<sim_world::RayQuery> rays;
  for (int i = 0; i < 10000; ++i)
    rays.push_back({Vector3d(0, 0, 20) + 5.0 * randomUnit(rng), randomUnit(rng), 40.0});
  const auto ranges = w.raycast(rays, 2);
  ASSERT_EQ(ranges.size(), rays.size());
  int hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const auto single = w.raycast(rays[i].origin, rays[i].direction, rays[i].max_range);
    ASSERT_EQ(single.has_value(), std::isfinite(ranges[i])) << i;
    if (single) {
      ++hits;
      EXPECT_EQ(*single, ranges[i]);
    }
  }
  EXPECT_GT(hits, 1000);
}

TEST(Crossings, ThroughTwoOverlappingBoxesAndInsideTest) {
  sim_world::TriangleMesh m = sim_world::makeBox({Vector3d(0, 0, 0), Vector3d(2, 2, 2)});
  m.append(sim_world::makeBox({Vector3d(1, 0.5, 0.5), Vector3d(4, 1.5, 1.5)}));
  const World w = World::fromMesh("boxes", m);
  const auto c = w.crossings(Vector3d(-1, 1, 1), Vector3d::UnitX(), 10.0);
  ASSERT_EQ(c.size(), 4u);
  const double expected[4] = {1, 2, 3, 5};
  const bool entering[4] = {true, true, false, false};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(c[i].range, expected[i], kMm);
    EXPECT_EQ(c[i].entering, entering[i]);
  }
  EXPECT_TRUE(w.insideSolid(Vector3d(1.5, 1, 1)));   // inside both
  EXPECT_TRUE(w.insideSolid(Vector3d(3.5, 1, 1)));   // inside the second only
  EXPECT_FALSE(w.insideSolid(Vector3d(3.5, 1.8, 1)));
  EXPECT_FALSE(w.insideSolid(Vector3d(1, 1, 2.5)));
}

TEST(Crossings, BelowATerrainIsSolid) {
  const World w = World::fromMesh(
      "terrain", sim_world::makeHeightfield(-10, -10, 10, 10, 20, 20,
                                            [](double x, double y) { return 1.0 + 0.1 * x + 0.05 * y; }));
  EXPECT_TRUE(w.insideSolid(Vector3d(2, 3, 1.0)));   // terrain at 1.35
  EXPECT_FALSE(w.insideSolid(Vector3d(2, 3, 1.5)));
  const auto down = w.raycast(Vector3d(2, 3, 10), -Vector3d::UnitZ(), 20.0);
  ASSERT_TRUE(down);
  EXPECT_NEAR(10.0 - *down, 1.35, kMm);
}

TEST(Collision, ClearanceIsTheDistanceToTheNearestFace) {
  const World w = World::fromMesh("box", sim_world::makeBox({Vector3d(0, 0, 0), Vector3d(2, 2, 2)}));
  EXPECT_NEAR(w.clearance(Vector3d(3.5, 1, 1), 10.0), 1.5, kMm);             // off a face
  EXPECT_NEAR(w.clearance(Vector3d(3, 3, 1), 10.0), std::sqrt(2.0), kMm);    // off an edge
  EXPECT_NEAR(w.clearance(Vector3d(3, 3, 3), 10.0), std::sqrt(3.0), kMm);    // off a corner
  EXPECT_DOUBLE_EQ(w.clearance(Vector3d(30, 1, 1), 5.0), 5.0);               // none near
  EXPECT_FALSE(w.collides(Vector3d(3.5, 1, 1), 1.4));
  EXPECT_TRUE(w.collides(Vector3d(3.5, 1, 1), 1.6));
  EXPECT_TRUE(w.collides(Vector3d(1.2, 1, 1.1), 0.5));  // wholly inside the solid
  EXPECT_THROW(w.clearance(Vector3d::Zero(), 0.0), std::invalid_argument);
}

TEST(Mesh, ClosedShapesEncloseTheirVolumeWithOutwardNormals) {
  auto volume = [](const sim_world::TriangleMesh& m) {
    double v = 0;
    for (const auto& t : m.triangles)
      v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
    return v;
  };
  EXPECT_NEAR(volume(sim_world::makeBox({Vector3d(1, 1, 1), Vector3d(3, 4, 5)})), 24.0, 1e-9);
  EXPECT_NEAR(volume(sim_world::makeOrientedBox(Vector3d(1, 2, 3), Vector3d(1, 2, 0.5), 0.7)), 8.0, 1e-9);
  EXPECT_NEAR(volume(sim_world::makeCylinder(Vector3d(1, 0, 0), Vector3d(1, 1, 0), 1.0, 3.0, 256)),
              M_PI * 3.0, 1e-3);
  EXPECT_NEAR(volume(sim_world::makeCone(Vector3d(0, 0, 1), 2.0, 3.0, 256)), M_PI * 4.0, 1e-2);
  EXPECT_NEAR(volume(sim_world::makeEllipsoid(Vector3d(1, 1, 1), Vector3d(1, 2, 3), 5)),
              4.0 / 3.0 * M_PI * 6.0, 0.05);
  EXPECT_NEAR(sim_world::makeEllipsoid(Vector3d::Zero(), Vector3d::Ones(), 5).area(), 4 * M_PI, 0.01);
  EXPECT_THROW(sim_world::makeCylinder(Vector3d::Zero(), Vector3d::UnitZ(), -1.0, 1.0), std::invalid_argument);
}

TEST(Samples, UniformDensityOnVisibleSurfaceOnly) {
  // A 2 m cube resting on a 20 m square: its bottom face and the ground under it are hidden.
  sim_world::TriangleMesh m = sim_world::makeHeightfield(-10, -10, 10, 10, 4, 4, [](double, double) { return 0.0; });
  m.append(sim_world::makeBox({Vector3d(0, 0, 0), Vector3d(2, 2, 2)}));
  const World w = World::fromMesh("cube_on_ground", m, Eigen::AlignedBox3d(Vector3d(-10, -10, 0), Vector3d(10, 10, 5)));
  const auto s = w.surfaceSamples(20.0, 7);
  const double visible_area = 400.0 - 4.0 + 5 * 4.0;
  EXPECT_NEAR(s.size() / visible_area, 20.0, 1.0);
  for (const auto& p : s) {
    const bool under_cube = p.x() > 0.01 && p.x() < 1.99 && p.y() > 0.01 && p.y() < 1.99 && p.z() < 0.01;
    EXPECT_FALSE(under_cube) << p.transpose();
  }
  EXPECT_EQ(s, w.surfaceSamples(20.0, 7)) << "deterministic per seed";
  EXPECT_NE(s, w.surfaceSamples(20.0, 8));
  EXPECT_THROW(w.surfaceSamples(0.0, 1), std::invalid_argument);
}

TEST(World, RejectsBadMeshes) {
  EXPECT_THROW(World::fromMesh("empty", {}), std::invalid_argument);
  sim_world::TriangleMesh bad;
  bad.vertices = {{0, 0, 0}, {1, 0, 0}};
  bad.triangles = {{0, 1, 2}};
  EXPECT_THROW(World::fromMesh("bad_index", bad), std::invalid_argument);
}
