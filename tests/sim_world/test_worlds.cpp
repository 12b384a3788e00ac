// The five procedural worlds: seeded, take-off area free, flyable above, and full of gaps.
#include <gtest/gtest.h>

#include "sim_world/catalog.hpp"
#include "sim_world/world.hpp"

using sim_world::World;
using Eigen::Vector3d;

namespace {

/// Share of vertical columns (on a 1 m grid) where a ray down from the box top leaves a solid
/// and then travels at least 1 m through free space before it meets the next one: free space
/// hidden under a surface, invisible to a survey from straight above.
double hiddenGapShare(const World& w) {
  const auto& b = w.box();
  int columns = 0, hidden = 0;
  for (double x = b.min().x() + 0.5; x < b.max().x(); x += 1.0) {
    for (double y = b.min().y() + 0.5; y < b.max().y(); y += 1.0) {
      ++columns;
      const auto c = w.crossings(Vector3d(x, y, b.max().z()), -Vector3d::UnitZ(), b.sizes().z());
      for (std::size_t i = 1; i < c.size(); ++i) {
        if (!c[i - 1].entering && c[i].entering && c[i].range - c[i - 1].range > 1.0) {
          ++hidden;
          break;
        }
      }
    }
  }
  return static_cast<double>(hidden) / columns;
}

}  // namespace

class EachWorld : public ::testing::TestWithParam<std::string> {};

TEST_P(EachWorld, HasThePapersScaleAndIsDeterministicPerSeed) {
  const World a = World::procedural(GetParam(), 7), b = World::procedural(GetParam(), 7);
  EXPECT_EQ(a.name(), GetParam());
  EXPECT_TRUE(a.box().sizes().isApprox(Vector3d(64, 64, 32)));
  EXPECT_GT(a.mesh().triangles.size(), 500u);
  EXPECT_GT(a.mesh().area(), 1.2 * 64 * 64) << "more than a bare floor";
  EXPECT_EQ(a.mesh().vertices, b.mesh().vertices);
  EXPECT_EQ(a.mesh().triangles, b.mesh().triangles);
  EXPECT_NE(a.mesh().vertices, World::procedural(GetParam(), 8).mesh().vertices);
}

TEST_P(EachWorld, HomeIsOnTheGroundWithAFreeTakeOffColumn) {
  const World w = World::procedural(GetParam(), 3);
  const Vector3d home = w.homePosition();
  EXPECT_NEAR(home.x(), w.box().min().x() + 4, 1e-9);
  EXPECT_NEAR(home.y(), w.box().min().y() + 4, 1e-9);
  const auto ground = w.raycast(home + Vector3d(0, 0, 5), -Vector3d::UnitZ(), 10.0);
  ASSERT_TRUE(ground);
  EXPECT_NEAR(*ground, 5.0, 0.01) << "home lies on the ground";
  for (double h = 3.5; h < w.box().max().z() - home.z() - 1.0; h += 1.0) {
    for (double a = 0; a < 2 * M_PI; a += M_PI / 4) {
      const Vector3d p = home + Vector3d(4 * std::cos(a), 4 * std::sin(a), h);
      EXPECT_FALSE(w.collides(p, 1.0)) << "at " << p.transpose();
    }
  }
}

TEST_P(EachWorld, LeavesRoomToFlyOverEverything) {
  const World w = World::procedural(GetParam(), 3);
  const auto& b = w.box();
  for (double x = b.min().x() + 1; x < b.max().x(); x += 2.0)
    for (double y = b.min().y() + 1; y < b.max().y(); y += 2.0)
      ASSERT_FALSE(w.collides(Vector3d(x, y, b.max().z() - 3.0), 1.5)) << x << ", " << y;
}

TEST_P(EachWorld, HidesFreeSpaceUnderSurfaces) {
  const double share = hiddenGapShare(World::procedural(GetParam(), 5));
  EXPECT_GT(share, 0.01) << "no overhangs, canopies, decks or caves";
  EXPECT_LT(share, 0.9);
}

TEST_P(EachWorld, GroundTruthSamplesLieInTheBox) {
  const World w = World::procedural(GetParam(), 2);
  const auto s = w.surfaceSamples(0.5, 1);
  EXPECT_GT(s.size(), 0.5 * 64 * 64 * 0.9);
  for (const auto& p : s) ASSERT_TRUE(w.box().contains(p));
}

INSTANTIATE_TEST_SUITE_P(Catalog, EachWorld,
                         ::testing::Values("urban", "bridge", "forest", "industrial", "quarry"));

TEST(Worlds, EveryCatalogNameBuildsAndUnknownNamesAreListed) {
  for (const auto& e : sim_world::catalog()) EXPECT_NO_THROW(World::procedural(e.name, 1)) << e.name;
  try {
    World::procedural("atlantis", 1);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("atlantis"), std::string::npos);
    for (const auto& w : sim_world::catalog()) EXPECT_NE(msg.find(w.name), std::string::npos) << msg;
  }
}

TEST(Worlds, GapMeasureIsZeroForABlockWorld) {
  // Boxes standing on flat ground hide nothing from above: the measure must say so.
  sim_world::TriangleMesh m = sim_world::makeHeightfield(-32, -32, 32, 32, 8, 8, [](double, double) { return 0.0; });
  m.append(sim_world::makeBox({Vector3d(-10, -10, 0), Vector3d(0, 5, 12)}));
  m.append(sim_world::makeBox({Vector3d(5, 5, 0), Vector3d(15, 20, 6)}));
  const World w = World::fromMesh("blocks", m, Eigen::AlignedBox3d(Vector3d(-32, -32, 0), Vector3d(32, 32, 32)));
  EXPECT_EQ(hiddenGapShare(w), 0.0);
}

TEST(Worlds, TheBridgeDeckSpansOpenAirAndTheQuarryHasACave) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const World bridge = World::procedural("bridge", seed);
    double best_gap = 0;  // free height under the deck, between the piers, over the river
    for (double y = -12; y < 12; y += 0.5) {
      const auto c = bridge.crossings(Vector3d(-5.5, y, 31.5), -Vector3d::UnitZ(), 32.0);
      if (c.size() >= 3 && c[0].entering && !c[1].entering) best_gap = std::max(best_gap, c[2].range - c[1].range);
    }
    EXPECT_GT(best_gap, 8.0) << "seed " << seed;

    const World quarry = World::procedural("quarry", seed);
    double deepest = 0;  // how far a level ray at 3 m goes past the cliff face
    for (double x = -30; x < 30; x += 0.5)
      deepest = std::max(deepest, quarry.raycast(Vector3d(x, 0, 3), Vector3d::UnitY(), 40.0).value_or(40.0));
    EXPECT_GT(deepest, 8.5 + 10.0) << "seed " << seed << ": no cave 10 m deep behind the face";
    EXPECT_LT(deepest, 40.0) << "seed " << seed << ": the cave has a back wall";
  }
}

TEST(Worlds, TheTownIsSurveyScaleSeededWithAFreeHomeRoomAboveAndHiddenGaps) {
  const World a = World::procedural("town", 4), b = World::procedural("town", 4);
  EXPECT_TRUE(a.box().sizes().isApprox(Vector3d(512, 512, 48)));
  EXPECT_EQ(a.mesh().vertices, b.mesh().vertices);
  EXPECT_NE(a.mesh().vertices, World::procedural("town", 5).mesh().vertices);
  EXPECT_GT(a.mesh().area(), 2.0 * 512 * 512) << "buildings and trees over the ground";
  const Vector3d home = a.homePosition();
  EXPECT_NEAR(home.x(), a.box().min().x() + 4, 1e-9);
  EXPECT_NEAR(home.y(), a.box().min().y() + 4, 1e-9);
  EXPECT_NEAR(a.raycast(home + Vector3d(0, 0, 5), -Vector3d::UnitZ(), 10.0).value_or(0.0), 5.0, 0.01);
  for (double h = 3.5; h < a.box().max().z() - 1.0; h += 2.0)
    for (double ang = 0; ang < 2 * M_PI; ang += M_PI / 4)
      EXPECT_FALSE(a.collides(home + Vector3d(4 * std::cos(ang), 4 * std::sin(ang), h), 1.0));
  for (double x = a.box().min().x() + 1; x < a.box().max().x(); x += 4.0)
    for (double y = a.box().min().y() + 1; y < a.box().max().y(); y += 4.0)
      ASSERT_FALSE(a.collides(Vector3d(x, y, a.box().max().z() - 3.0), 1.5)) << x << ", " << y;
  const double share = hiddenGapShare(a);
  EXPECT_GT(share, 0.01) << "no gateways, arcades, canopies or crowns";
  EXPECT_LT(share, 0.9);
}

TEST(Worlds, OnlyTheTownIsMarkedSurveyScale) {
  for (const auto& e : sim_world::catalog()) {
    const World w = World::procedural(e.name, 1);
    EXPECT_EQ(e.survey_scale, w.box().sizes().x() > 64.0) << e.name;
  }
}
