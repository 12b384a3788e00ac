#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>

#include "mapping/frontiers.hpp"
#include "scan_fixtures.hpp"

using mapping::Occupancy;

namespace {

/// A map at 1 m with free blocks [lo, hi] (cell indices, inclusive) and occupied cells,
/// written through OctoMap and loaded back (the public way to get an exact map).
mapping::OccupancyMap handMadeMap(const std::vector<std::pair<Eigen::Vector3i, Eigen::Vector3i>>& free_blocks,
                                  const std::vector<Eigen::Vector3i>& occupied = {}) {
  octomap::OcTree t(1.0);
  for (const auto& [lo, hi] : free_blocks)
    for (int x = lo.x(); x <= hi.x(); ++x)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int z = lo.z(); z <= hi.z(); ++z) t.updateNode(x + 0.5, y + 0.5, z + 0.5, false);
  for (const auto& c : occupied) t.updateNode(c.x() + 0.5, c.y() + 0.5, c.z() + 0.5, true);
  const std::string path = ::testing::TempDir() + "frontiers_hand.ot";
  t.write(path);
  return mapping::OccupancyMap::load(path);
}

const Eigen::AlignedBox3d kEverywhere(Eigen::Vector3d::Constant(-100), Eigen::Vector3d::Constant(100));

}  // namespace

TEST(Frontiers, SurfaceOfAFreeBlockIsOneCluster) {
  const auto map = handMadeMap({{{0, 0, 0}, {4, 4, 4}}});
  const auto clusters = mapping::findFrontiers(map, kEverywhere);
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_EQ(clusters[0].size(), 125u - 27u);  // the block's 5^3 cells minus its 3^3 interior
  EXPECT_TRUE(clusters[0].centroid.isApprox(Eigen::Vector3d(2.5, 2.5, 2.5)));
  EXPECT_TRUE(clusters[0].bounds.min().isApprox(Eigen::Vector3d(0.5, 0.5, 0.5)));
  for (const auto& c : clusters[0].cells) EXPECT_EQ(map.occupancy(c), Occupancy::Free);
}

TEST(Frontiers, AnOccupiedWallClosesItsFace) {
  std::vector<Eigen::Vector3i> wall;
  for (int y = 0; y <= 4; ++y)
    for (int z = 0; z <= 4; ++z) wall.push_back({-1, y, z});
  const auto map = handMadeMap({{{0, 0, 0}, {4, 4, 4}}}, wall);
  const auto clusters = mapping::findFrontiers(map, kEverywhere);
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_EQ(clusters[0].size(), 98u - 9u);  // the x = 0 face's 3x3 middle now sees only known cells
}

TEST(Frontiers, SeparateBlocksAreSeparateClustersLargestFirst) {
  const auto map = handMadeMap({{{0, 0, 0}, {4, 4, 4}}, {{10, 0, 0}, {11, 1, 1}}});
  auto clusters = mapping::findFrontiers(map, kEverywhere);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].size(), 98u);
  EXPECT_EQ(clusters[1].size(), 8u);
  EXPECT_TRUE(clusters[1].centroid.isApprox(Eigen::Vector3d(11, 1, 1)));
  mapping::FrontierParams p;
  p.min_cluster_size = 9;
  EXPECT_EQ(mapping::findFrontiers(map, kEverywhere, p).size(), 1u);
}

TEST(Frontiers, TheBoxLimitsCellsButNotNeighbours) {
  const auto map = handMadeMap({{{0, 0, 0}, {4, 4, 4}}});
  // x in [0, 2): the cells of columns x = 0 and 1. Their x + 1 neighbours are free, outside
  // the box, so only the block's real surface counts.
  const Eigen::AlignedBox3d half(Eigen::Vector3d(-10, -10, -10), Eigen::Vector3d(1.99, 10, 10));
  const auto clusters = mapping::findFrontiers(map, half);
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_EQ(clusters[0].size(), 25u + 16u);  // the x = 0 face, plus the x = 1 ring
  for (const auto& c : clusters[0].cells) EXPECT_LT(c.x(), 2.0);
  EXPECT_TRUE(mapping::findFrontiers(map, Eigen::AlignedBox3d(Eigen::Vector3d(50, 50, 50), Eigen::Vector3d(60, 60, 60))).empty());
}

TEST(Frontiers, EmptyMapAndOversizedBox) {
  const mapping::OccupancyMap empty(0.25);
  EXPECT_TRUE(mapping::findFrontiers(empty, kEverywhere).empty());
  const auto map = handMadeMap({{{0, 0, 0}, {4, 4, 4}}});
  mapping::FrontierParams p;
  p.max_grid_cells = 100;
  EXPECT_THROW(mapping::findFrontiers(map, kEverywhere, p), std::invalid_argument);
}

// On a scanned map, the clusters' cells are exactly the free cells with an unknown face
// neighbour, checked cell by cell through OccupancyMap::occupancy.
TEST(Frontiers, MatchBruteForceOnAScannedMap) {
  mapping::MapParams mp;
  mp.max_range = 20.0;
  mp.no_return_clear_range = 20.0;
  mapping::OccupancyMap map(mp);
  for (const auto& s : mapping::test::flight(6, 9)) map.insertScan(s);
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-8, -6, 0), Eigen::Vector3d(6, 6, 8));
  mapping::FrontierParams p;
  p.min_cluster_size = 1;
  std::set<std::tuple<long, long, long>> found;
  const double r = map.resolution();
  const auto cellOf = [&](const Eigen::Vector3d& c) {
    return std::make_tuple(std::lround(c.x() / r - 0.5), std::lround(c.y() / r - 0.5), std::lround(c.z() / r - 0.5));
  };
  for (const auto& k : mapping::findFrontiers(map, box, p))
    for (const auto& c : k.cells) found.insert(cellOf(c));
  std::set<std::tuple<long, long, long>> expected;
  for (double x = box.min().x() + r / 2; x < box.max().x(); x += r)
    for (double y = box.min().y() + r / 2; y < box.max().y(); y += r)
      for (double z = box.min().z() + r / 2; z < box.max().z(); z += r) {
        const Eigen::Vector3d c(x, y, z);
        if (map.occupancy(c) != Occupancy::Free) continue;
        bool open = false;
        for (int a = 0; a < 3; ++a)
          for (double s : {-r, r}) open |= map.occupancy(c + s * Eigen::Vector3d::Unit(a)) == Occupancy::Unknown;
        if (open) expected.insert(cellOf(c));
      }
  EXPECT_GT(expected.size(), 100u);
  std::size_t missing = 0, extra = 0;
  for (const auto& c : expected) missing += !found.count(c);
  for (const auto& c : found) extra += !expected.count(c);
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(extra, 0u);
  for (const auto& c : found)
    if (!expected.count(c)) {
      ADD_FAILURE() << "extra " << std::get<0>(c) << " " << std::get<1>(c) << " " << std::get<2>(c);
      break;
    }
  for (const auto& c : expected)
    if (!found.count(c)) {
      ADD_FAILURE() << "missing " << std::get<0>(c) << " " << std::get<1>(c) << " " << std::get<2>(c);
      break;
    }
}

// Kept up to date scan by scan from the change log (clustered after every other scan, only
// updated after the rest), the tracker's clusters are findFrontiers', cell for cell and in the
// same order; a log too short to reach back makes it rasterise the box again, with the same
// result.
TEST(FrontierTracker, EqualsFindFrontiersAfterEveryScan) {
  for (const std::size_t log_capacity : {std::size_t(1) << 20, std::size_t(50)}) {
    mapping::MapParams mp;
    mp.max_range = 20.0;
    mp.change_log_capacity = log_capacity;
    mapping::OccupancyMap map(mp);
    const Eigen::AlignedBox3d box(Eigen::Vector3d(-8, -6, 0), Eigen::Vector3d(6, 6, 8));
    mapping::FrontierTracker tracker(map, box);
    EXPECT_TRUE(tracker.clusters(map).empty());
    std::size_t compared = 0;
    bool cluster_now = false;
    for (const auto& s : mapping::test::flight(8, 4)) {
      map.insertScan(s);
      cluster_now = !cluster_now;
      if (!cluster_now) {
        tracker.update(map);
        continue;
      }
      const auto expected = mapping::findFrontiers(map, box);
      const auto got = tracker.clusters(map);
      ASSERT_EQ(got.size(), expected.size()) << "log capacity " << log_capacity;
      for (std::size_t k = 0; k < got.size(); ++k) {
        ASSERT_EQ(got[k].cells, expected[k].cells) << "cluster " << k;
        compared += got[k].size();
      }
    }
    EXPECT_GT(compared, 1000u);
  }
}

namespace {

using Balls = std::vector<mapping::FrontierTracker::Ball>;

/// spreadCells by its definition, from the clusters: per cube the cell outside the balls
/// nearest its centre, equal distances to the first in grid order (z, then y, then x).
std::vector<Eigen::Vector3d> spreadFromClusters(const std::vector<mapping::FrontierCluster>& clusters, double spacing,
                                                const Balls& kept_out) {
  using Key = std::tuple<long, long, long>;
  const auto gridOrder = [](const Eigen::Vector3d& c) { return std::make_tuple(c.z(), c.y(), c.x()); };
  std::map<Key, std::pair<double, Eigen::Vector3d>> best;
  for (const auto& cluster : clusters)
    for (const Eigen::Vector3d& c : cluster.cells) {
      if (std::any_of(kept_out.begin(), kept_out.end(), [&](const auto& b) { return (c - b.centre).norm() < b.radius; }))
        continue;
      const Eigen::Vector3d cube = (c / spacing).array().floor();
      const double d2 = (c - (cube.array() + 0.5).matrix() * spacing).squaredNorm();
      const Key key{long(cube.z()), long(cube.y()), long(cube.x())};
      const auto [it, fresh] = best.try_emplace(key, d2, c);
      if (!fresh && (d2 < it->second.first || (d2 == it->second.first && gridOrder(c) < gridOrder(it->second.second))))
        it->second = {d2, c};
    }
  std::vector<Eigen::Vector3d> cells;
  for (const auto& [key, b] : best) cells.push_back(b.second);
  return cells;
}

}  // namespace

// Spread over a scanned map, the cells are those chosen from the clusters, cube by cube, after
// every scan: with no ball kept out, with one round the vehicle, and with small balls round
// the cells chosen without any, so that their cubes' next cells stand in.
TEST(FrontierTracker, SpreadCellsAreTheClustersNearestCubeCentres) {
  mapping::MapParams mp;
  mp.max_range = 20.0;
  mapping::OccupancyMap map(mp);
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-8, -6, 0), Eigen::Vector3d(6, 6, 8));
  mapping::FrontierTracker tracker(map, box);
  const Eigen::Vector3d vehicle(0, 0, 2);
  std::size_t compared = 0;
  for (const auto& s : mapping::test::flight(8, 4)) {
    map.insertScan(s);
    const auto clusters = mapping::findFrontiers(map, box);
    for (const double spacing : {2.0, 3.0}) {
      Balls round_the_first;
      for (const Eigen::Vector3d& c : tracker.spreadCells(map, spacing)) round_the_first.push_back({c, 0.6});
      for (const Balls& kept_out : {Balls{}, Balls{{vehicle, 4.0}}, round_the_first}) {
        const auto expected = spreadFromClusters(clusters, spacing, kept_out);
        ASSERT_EQ(tracker.spreadCells(map, spacing, kept_out), expected) << spacing << " " << kept_out.size();
        compared += expected.size();
      }
    }
  }
  EXPECT_GT(compared, 100u);
}

// A frontier list long enough for four threads: a free slab two cells thick (every cell a
// frontier cell), with specks above it that are nearer some cubes' centres. Split over threads,
// the spread is the one of a single thread, and the one the clusters give.
TEST(FrontierTracker, SpreadCellsOnSeveralThreadsAreThoseOfOne) {
  std::vector<std::pair<Eigen::Vector3i, Eigen::Vector3i>> blocks{{{0, 0, 0}, {269, 269, 1}}};
  for (int x = 8; x < 270; x += 16)
    for (int y = 8; y < 270; y += 32) blocks.push_back({{x, y, 5}, {x, y, 5}});
  const mapping::OccupancyMap map = handMadeMap(blocks);
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(271, 271, 8));
  mapping::FrontierParams one, four;
  one.threads = 1;
  four.threads = 4;
  mapping::FrontierTracker on_one(map, box, one), on_four(map, box, four);
  const auto clusters = mapping::findFrontiers(map, box);
  ASSERT_EQ(clusters.size(), 1u) << "the specks are below min_cluster_size";
  ASSERT_GE(clusters[0].size(), 4u * 32768u);
  for (const Balls& kept_out : {Balls{}, Balls{{Eigen::Vector3d(100, 100, 4), 40.0}}}) {
    const auto spread = on_four.spreadCells(map, 16.0, kept_out);
    EXPECT_EQ(spread, on_one.spreadCells(map, 16.0, kept_out)) << kept_out.size();
    EXPECT_EQ(spread, spreadFromClusters(clusters, 16.0, kept_out)) << kept_out.size();
  }
}

// A speck of frontier (a cluster below min_cluster_size) nearer a cube's centre gives way to
// the cluster beside it; a ball round that cell gives way to the cluster's next cell (of equal
// distances, the first in grid order); kept out whole, the cluster leaves its cube empty; a
// bad spacing is an error.
TEST(FrontierTracker, SpreadCellsSkipSpecksAndTheBallsKeptOut) {
  const mapping::OccupancyMap map = handMadeMap({{{0, 0, 0}, {1, 1, 1}}, {{4, 4, 4}, {4, 4, 4}}});
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-2, -2, -2), Eigen::Vector3d(8, 8, 8));
  mapping::FrontierTracker tracker(map, box);
  const Balls far_away{{Eigen::Vector3d(100, 100, 100), 1.0}};
  const auto cells = tracker.spreadCells(map, 8.0, far_away);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0], Eigen::Vector3d(1.5, 1.5, 1.5));
  const auto next = tracker.spreadCells(map, 8.0, {{Eigen::Vector3d(1.5, 1.5, 1.5), 0.5}});
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0], Eigen::Vector3d(1.5, 1.5, 0.5));
  EXPECT_TRUE(tracker.spreadCells(map, 8.0, {{Eigen::Vector3d(1, 1, 1), 3.0}}).empty());
  EXPECT_THROW(tracker.spreadCells(map, 0.0, far_away), std::invalid_argument);
}
