// A box larger than the paper's is simulated in tiles (SimulationParams::tile_size): the
// layout, what each tile is given, a tile's gain kept while no colliders reach it, and the
// measured quality over a 512 m ground with holes of known places and sizes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "nbv/generator.hpp"
#include "tiling.hpp"

namespace {

using Points = std::vector<Eigen::Vector3f>;

struct RoundHole {
  Eigen::Vector2f centre;
  float radius;
};

nbv::Box square(float half, float z0, float z1) {
  return nbv::Box{Eigen::Vector3f(-half, -half, z0), Eigen::Vector3f(half, half, z1)};
}

/// A ground plane at z = 0 on a square lattice of `spacing` over the box, with round holes.
Points groundWithHoles(const nbv::Box& box, float spacing, const std::vector<RoundHole>& holes) {
  Points pts;
  for (float y = box.min.y() + spacing / 2; y < box.max.y(); y += spacing) {
    for (float x = box.min.x() + spacing / 2; x < box.max.x(); x += spacing) {
      const Eigen::Vector2f p(x, y);
      const bool in_hole = std::any_of(holes.begin(), holes.end(),
                                       [&](const RoundHole& h) { return (p - h.centre).norm() < h.radius; });
      if (!in_hole) pts.emplace_back(x, y, 0.f);
    }
  }
  return pts;
}

/// Holes 0.5-3 m in radius, at least 24 m apart and 10 m inside the box, drawn from `seed`;
/// the first few straddle the tiles' core edges (x or y a multiple of 64 m).
std::vector<RoundHole> holes(std::size_t count, float half, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> place(-half + 10.f, half - 10.f), radius(0.5f, 3.0f);
  std::vector<RoundHole> out = {{{0.f, 40.f}, 2.0f}, {{-64.f, -100.f}, 1.2f}, {{128.f, 64.f}, 2.6f}};
  while (out.size() < count) {
    const RoundHole h{{place(rng), place(rng)}, radius(rng)};
    if (std::all_of(out.begin(), out.end(), [&](const RoundHole& o) { return (o.centre - h.centre).norm() > 24.f; }))
      out.push_back(h);
  }
  return out;
}

}  // namespace

TEST(Tiling, APaperSizedBoxIsOneSimulationAndALargerOneIsTiledIntoCoresThatPartitionIt) {
  nbv::SimulationParams p;
  EXPECT_FALSE(nbv::detail::isTiled(p, square(32, 0, 32)));
  EXPECT_FALSE(nbv::detail::isTiled(p, square(40, 0, 32))) << "80 m: one core with its overlaps";
  const nbv::Box big{Eigen::Vector3f(-256, -200, 0), Eigen::Vector3f(256, 100.3f, 48)};
  ASSERT_TRUE(nbv::detail::isTiled(p, big));
  const auto tiles = nbv::detail::tileLayout(p, big);
  ASSERT_EQ(tiles.size(), 8u * 5u);
  // Every gain cell of the box lies in exactly one core; each box is its core widened by the
  // overlap (16 cells of 0.5 m) within the box, and has the density of the paper's box.
  const int cells_x = 1024, cells_y = 601;
  std::vector<int> owners(std::size_t(cells_x) * cells_y, 0);
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    const auto& t = tiles[k];
    EXPECT_LE((t.core_hi[0] - t.core_lo[0]) * p.gain_cell_horizontal, p.tile_size);
    for (int y = t.core_lo[1]; y < t.core_hi[1]; ++y)
      for (int x = t.core_lo[0]; x < t.core_hi[0]; ++x) ++owners[std::size_t(y) * cells_x + x];
    for (int a = 0; a < 2; ++a) {
      EXPECT_EQ(t.box_lo[a], std::max(0, t.core_lo[a] - 16));
      EXPECT_EQ(t.box_hi[a], std::min(a == 0 ? cells_x : cells_y, t.core_hi[a] + 16));
      EXPECT_FLOAT_EQ(t.box.min[a], big.min[a] + t.box_lo[a] * 0.5f);
    }
    EXPECT_FLOAT_EQ(t.box.max.z(), 48.f);
    const nbv::SimulationParams tp = nbv::detail::tileParams(p, t, std::uint32_t(k), 1);
    const float area = (t.box.max.x() - t.box.min.x()) * (t.box.max.y() - t.box.min.y());
    EXPECT_NEAR(tp.particle_count, p.particle_count * area / (64.f * 64.f), 1.0);
    EXPECT_EQ(tp.tile_size, 0.f);
    EXPECT_NE(tp.seed, p.seed);
  }
  EXPECT_EQ(tiles.back().box.max.y(), big.max.y());
  EXPECT_TRUE(std::all_of(owners.begin(), owners.end(), [](int n) { return n == 1; }));
}

TEST(Tiling, ATileRunsOnlyWhenNewCollidersReachedItsBox) {
  nbv::SimulationParams p;
  p.max_steps = 200;
  p.check_interval = 100;
  const nbv::Box box = square(128, -2, 14);
  auto g = nbv::NbvGenerator::create(nbv::Backend::Cpu, p, box);
  // A patch of ground with a hole inside one core, far from every other tile.
  const nbv::Box patch{Eigen::Vector3f(-120, -120, -2), Eigen::Vector3f(-80, -80, 14)};
  g->addColliders(groundWithHoles(patch, nbv::colliderMinDistance(p), {{{-100.f, -100.f}, 2.f}}));
  const nbv::NbvResult first = g->run(Eigen::Vector3f(-100, -100, 8));
  EXPECT_EQ(first.tiles, 16u);
  EXPECT_EQ(first.tiles_run, 1u) << "only the corner tile has colliders";
  // The hole is a gap (so is the patch's rim, that particles fall off).
  EXPECT_TRUE(std::any_of(first.viewpoints.begin(), first.viewpoints.end(), [](const nbv::Viewpoint& v) {
    return (v.gap.head<2>() - Eigen::Vector2f(-100, -100)).norm() < 3.f;
  }));
  const nbv::NbvResult again = g->run(Eigen::Vector3f(0, 0, 8));
  EXPECT_EQ(again.tiles_run, 0u);
  ASSERT_EQ(again.viewpoints.size(), first.viewpoints.size());
  EXPECT_EQ(again.viewpoints[0].gap, first.viewpoints[0].gap);
  EXPECT_EQ(again.viewpoints[0].gain, first.viewpoints[0].gain);
  // Colliders on a core edge reach the tiles on both sides.
  g->addColliders({Eigen::Vector3f(0.f, -100.f, 0.f)});
  EXPECT_EQ(g->run(Eigen::Vector3f(0, 0, 8)).tiles_run, 2u);
}

TEST(Tiling, TheCpuBackendIsDeterministicOverTiles) {
  nbv::SimulationParams p;
  p.max_steps = 200;
  const nbv::Box box = square(64, -2, 14);
  const Points ground = groundWithHoles(box, nbv::colliderMinDistance(p), {{{-30.f, 10.f}, 2.f}, {{0.f, 0.f}, 1.5f}, {{40.f, -40.f}, 2.5f}});
  std::vector<nbv::Viewpoint> runs[2];
  for (int k = 0; k < 2; ++k) {
    p.cpu_threads = 1 + k;
    auto g = nbv::NbvGenerator::create(nbv::Backend::Cpu, p, box);
    g->addColliders(ground);
    runs[k] = g->run(Eigen::Vector3f(0, 0, 8)).viewpoints;
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  ASSERT_FALSE(runs[0].empty());
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    EXPECT_EQ(runs[0][i].gap, runs[1][i].gap);
    EXPECT_EQ(runs[0][i].gain, runs[1][i].gain);
  }
}

// The measured quality of issue 34: over a 512 x 512 m ground with 40 round holes of 0.5-3 m
// radius, the ranked gaps find at least 90 % of the holes 1.5 m wide or more, and rank the
// wider higher; a hole on a core edge is one gap, not two.
TEST(Tiling, FindsNineInTenHolesOfAFiveHundredMetreGroundAndRanksTheWiderHigher) {
  nbv::SimulationParams p;
  p.max_steps = 200;
  p.max_viewpoints = 100;
  const nbv::Box box = square(256, -2, 14);
  const std::vector<RoundHole> truth = holes(40, 256, 7);
  auto g = nbv::NbvGenerator::create(nbv::Backend::Cpu, p, box);
  g->addColliders(groundWithHoles(box, nbv::colliderMinDistance(p), truth));
  const nbv::NbvResult r = g->run(Eigen::Vector3f(-250, -250, 8));
  EXPECT_EQ(r.tiles, 64u);
  EXPECT_EQ(r.tiles_run, 64u);
  // Each hole's best rank (0 = not found): a gap within its radius and a metre beyond.
  std::vector<int> rank(truth.size(), 0);
  std::set<std::size_t> matched;
  for (const nbv::Viewpoint& v : r.viewpoints) {
    for (std::size_t h = 0; h < truth.size(); ++h) {
      if ((v.gap.head<2>() - truth[h].centre).norm() > truth[h].radius + 1.f) continue;
      EXPECT_EQ(rank[h], 0) << "hole " << h << " at " << truth[h].centre.transpose() << " is two gaps";
      if (rank[h] == 0) rank[h] = v.rank;
      matched.insert(std::size_t(v.rank));
    }
  }
  int wide = 0, found = 0;
  for (std::size_t h = 0; h < truth.size(); ++h) {
    if (2.f * truth[h].radius < 1.5f) continue;
    ++wide;
    found += rank[h] > 0;
  }
  EXPECT_GE(found, 0.9 * wide) << found << " of " << wide << " holes 1.5 m wide or more";
  // The wider ranked higher: of two found holes whose radii differ by 0.75 m or more, the
  // wider has the better rank, in nine pairs of ten at least.
  int pairs = 0, ordered = 0;
  for (std::size_t a = 0; a < truth.size(); ++a) {
    for (std::size_t b = 0; b < truth.size(); ++b) {
      if (rank[a] == 0 || rank[b] == 0 || truth[a].radius < truth[b].radius + 0.75f) continue;
      ++pairs;
      ordered += rank[a] < rank[b];
    }
  }
  ASSERT_GT(pairs, 50);
  EXPECT_GE(ordered, 0.9 * pairs) << ordered << " of " << pairs << " pairs";
  // Every ranked gap is a hole: flat ground elsewhere has nothing to fall through.
  EXPECT_EQ(matched.size(), r.viewpoints.size());
}

TEST(Tiling, TheOpenEdgesOfACloudThatEndsInsideTheBoxAreNoGaps) {
  // A 96 m ground with holes, in a box 4 m wider on every side (as nbv plan derives one):
  // particles poured beyond the ground's edge fall past it. Counted, they rank the edge as
  // gaps; with count_open_edges off every ranked gap is a hole.
  nbv::SimulationParams p;
  p.max_viewpoints = 30;
  p.fall_steps_factor = 2.f;
  const nbv::Box ground = square(48, -2, 14), box = square(52, -2, 14);
  const std::vector<RoundHole> truth = {{{-20.f, -20.f}, 2.5f}, {{15.f, -25.f}, 2.0f}, {{25.f, 20.f}, 2.8f},
                                        {{-18.f, 22.f}, 1.5f}, {{0.f, 0.f}, 2.2f}};
  const Points cloud = groundWithHoles(ground, nbv::colliderMinDistance(p), truth);
  const auto gapsOf = [&](bool count_open_edges) {
    nbv::SimulationParams q = p;
    q.count_open_edges = count_open_edges;
    auto g = nbv::NbvGenerator::create(nbv::Backend::Cpu, q, box);
    g->addColliders(cloud);
    return g->run(Eigen::Vector3f(-45, -45, 8));
  };
  const auto onHole = [&](const nbv::Viewpoint& v) {
    return std::any_of(truth.begin(), truth.end(),
                       [&](const RoundHole& h) { return (v.gap.head<2>() - h.centre).norm() <= h.radius + 1.f; });
  };
  const auto atEdge = [](const nbv::Viewpoint& v) { return v.gap.head<2>().cwiseAbs().maxCoeff() > 46.f; };
  const nbv::NbvResult counted = gapsOf(true);
  EXPECT_TRUE(std::any_of(counted.viewpoints.begin(), counted.viewpoints.end(), atEdge))
      << "the particles poured off the ground's edge were expected to rank it";
  const nbv::NbvResult kept_out = gapsOf(false);
  std::set<std::size_t> found;
  for (const nbv::Viewpoint& v : kept_out.viewpoints) {
    EXPECT_FALSE(atEdge(v)) << "gap " << v.rank << " at " << v.gap.transpose() << " lies on the open edge";
    EXPECT_TRUE(onHole(v)) << "gap " << v.rank << " at " << v.gap.transpose() << " is no hole";
    for (std::size_t h = 0; h < truth.size(); ++h)
      if ((v.gap.head<2>() - truth[h].centre).norm() <= truth[h].radius + 1.f) found.insert(h);
  }
  EXPECT_EQ(found.size(), truth.size()) << "holes found";
}

TEST(Tiling, TheStepBudgetFollowsTheBoxsDrop) {
  // Flat ground at z = 0: particles are poured free_fall_clearance above it and count as far
  // below, a drop of 4 m; with no convergence possible a run takes the budget whole.
  nbv::SimulationParams p;
  p.fall_steps_factor = 2.f;
  p.min_fall_steps = 20;
  p.min_gain_events = 1u << 30;
  const nbv::Box box = square(32, -4, 10);
  auto g = nbv::NbvGenerator::create(nbv::Backend::Cpu, p, box);
  g->addColliders(groundWithHoles(box, nbv::colliderMinDistance(p), {{{0.f, 0.f}, 2.f}}));
  const std::uint32_t fall = nbv::fallSteps(2.f * p.free_fall_clearance, p);
  // From rest, damped at 1/s: 9.81 (t - 1 + e^-t) = 4 at t = 1.06 s; the displacement cap
  // (6.25 m/s) slows the last centimetres.
  EXPECT_NEAR(double(fall) * p.timestep, 1.07, 0.03);
  EXPECT_EQ(std::uint32_t(g->run(Eigen::Vector3f(0, -30, 6)).steps), 2 * fall);
  p.min_fall_steps = 3 * fall;  // the floor
  auto floored = nbv::NbvGenerator::create(nbv::Backend::Cpu, p, box);
  floored->addColliders(groundWithHoles(box, nbv::colliderMinDistance(p), {{{0.f, 0.f}, 2.f}}));
  EXPECT_EQ(std::uint32_t(floored->run(Eigen::Vector3f(0, -30, 6)).steps), 3 * fall);
}
