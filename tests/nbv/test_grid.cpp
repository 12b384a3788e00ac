#include <gtest/gtest.h>

#include <random>
#include <set>

#include "grid.hpp"

namespace {

nbv::GridGeometry makeGrid() {
  return nbv::GridGeometry{{-32.f, -32.f, 0.f}, {1.f, 1.f, 0.5f}, {64, 64, 64}};
}

TEST(GridGeometry, OutsidePositionsAreNeverAliased) {
  const auto g = makeGrid();
  EXPECT_EQ(g.linearIndex(g.cellOf(-32.5f, 0.f, 1.f)), nbv::GridGeometry::kOutside);
  EXPECT_EQ(g.linearIndex(g.cellOf(32.f, 0.f, 1.f)), nbv::GridGeometry::kOutside);
  EXPECT_EQ(g.linearIndex(g.cellOf(0.f, 0.f, -0.01f)), nbv::GridGeometry::kOutside);
  EXPECT_EQ(g.linearIndex(g.cellOf(0.f, 0.f, 32.f)), nbv::GridGeometry::kOutside);
  // One grid length beyond the edge is where a `%` hash would wrap back inside.
  EXPECT_EQ(g.linearIndex(g.cellOf(0.f + 64.f, 0.f, 1.f)), nbv::GridGeometry::kOutside);
}

TEST(GridGeometry, NegativeCoordinatesRoundDown) {
  const auto g = makeGrid();
  const nbv::Cell c = g.cellOf(-31.5f, -0.25f, 0.25f);
  EXPECT_EQ(c.x, 0);
  EXPECT_EQ(c.y, 31);
  EXPECT_EQ(c.z, 0);
}

TEST(GridGeometry, InsidePositionsMapToDistinctCellsOfTheirOwn) {
  const auto g = makeGrid();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.05f, 0.95f);
  std::set<std::uint32_t> seen;
  for (int z = 0; z < 64; z += 7) {
    for (int y = 0; y < 64; y += 5) {
      for (int x = 0; x < 64; x += 3) {
        const float px = g.origin[0] + (x + u(rng)) * g.cell[0];
        const float py = g.origin[1] + (y + u(rng)) * g.cell[1];
        const float pz = g.origin[2] + (z + u(rng)) * g.cell[2];
        const std::uint32_t idx = g.linearIndex(g.cellOf(px, py, pz));
        ASSERT_LT(idx, g.cellCount());
        EXPECT_EQ(idx, (std::uint32_t(z) * 64 + y) * 64 + x);
        EXPECT_TRUE(seen.insert(idx).second);
      }
    }
  }
}

}  // namespace
