// FUEL's frontier information structure: clusters split along their principal axis, and kept
// from map update to map update.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "mapping/frontier_structure.hpp"
#include "scan_fixtures.hpp"

using Eigen::Vector3d;

namespace {

/// Cells on a 0.1 m grid filling [x0, x1] x [y0, y1] at height z.
std::vector<Vector3d> sheet(double x0, double x1, double y0, double y1, double z) {
  std::vector<Vector3d> cells;
  for (double x = x0; x <= x1 + 1e-9; x += 0.1)
    for (double y = y0; y <= y1 + 1e-9; y += 0.1) cells.emplace_back(x, y, z);
  return cells;
}

using Key = std::tuple<long, long, long>;
Key keyOf(const Vector3d& p, double res) {
  return {std::lround(std::floor(p.x() / res)), std::lround(std::floor(p.y() / res)), std::lround(std::floor(p.z() / res))};
}

}  // namespace

TEST(FrontierSplit, ACompactClusterStaysWhole) {
  const auto pieces = mapping::splitAlongPrincipalAxis(mapping::makeFrontier(sheet(0, 2, 0, 2, 1), 0.3), 2.0, 0.3);
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_EQ(pieces[0].cells.size(), 21u * 21u);
  EXPECT_TRUE(pieces[0].centroid.isApprox(Vector3d(1, 1, 1)));
}

TEST(FrontierSplit, ALongStripIsCutAcrossItsLengthUntilEveryPieceIsSmall) {
  // 10 m along x: halves of 5 m still reach 2.5 m from their centre, quarters of 2.5 m do not.
  const std::vector<Vector3d> cells = sheet(0, 10, 0, 0.5, 1);
  const auto pieces = mapping::splitAlongPrincipalAxis(mapping::makeFrontier(cells, 0.3), 2.0, 0.3);
  ASSERT_EQ(pieces.size(), 4u);
  std::size_t total = 0;
  std::vector<std::pair<double, double>> spans;
  for (const auto& p : pieces) {
    total += p.cells.size();
    for (const Vector3d& f : p.filtered) EXPECT_LE((f - p.centroid).head<2>().norm(), 2.0);
    EXPECT_NEAR(p.bounds.sizes().y(), 0.5, 1e-9) << "each piece keeps the strip's full width";
    spans.emplace_back(p.bounds.min().x(), p.bounds.max().x());
  }
  EXPECT_EQ(total, cells.size());
  std::sort(spans.begin(), spans.end());
  for (std::size_t k = 0; k < spans.size(); ++k) {
    EXPECT_NEAR(spans[k].second - spans[k].first, 2.4, 0.11) << "quarters of the strip";
    // The cut runs through the column of cells at the centroid: its cells may fall either side.
    if (k > 0) {
      EXPECT_GE(spans[k].first, spans[k - 1].second - 1e-9) << "pieces do not interleave";
    }
  }
}

TEST(FrontierSplit, TheCutFollowsTheStripsAxisNotTheGrid) {
  // A strip 7 m long along the diagonal y = x: its halves lie side by side along (1, 1).
  std::vector<Vector3d> cells;
  for (double s = 0; s <= 7.0; s += 0.05)
    for (double w = -0.2; w <= 0.2; w += 0.05) cells.emplace_back(s / std::sqrt(2.0) - w / std::sqrt(2.0), s / std::sqrt(2.0) + w / std::sqrt(2.0), 1.0);
  const auto pieces = mapping::splitAlongPrincipalAxis(mapping::makeFrontier(cells, 0.3), 2.0, 0.3);
  ASSERT_EQ(pieces.size(), 2u);  // the halves reach 1.75 m from their centres
  const Eigen::Vector2d axis = Eigen::Vector2d(1, 1).normalized();
  const auto along = [&](const Vector3d& p) { return p.head<2>().dot(axis); };
  const double a = std::min(along(pieces[0].centroid), along(pieces[1].centroid));
  const double b = std::max(along(pieces[0].centroid), along(pieces[1].centroid));
  EXPECT_NEAR(a, 1.75, 0.1);
  EXPECT_NEAR(b, 5.25, 0.1);
  for (const auto& p : pieces) {
    const double mid = along(p.centroid);
    for (const Vector3d& c : p.cells) EXPECT_LE(std::abs(along(c) - mid), 2.0 + 1e-9);
  }
}

// Over a scanned flight: after every scan, each cluster's cells are frontier cells, no cell is
// in two clusters, none is too large, and a cluster outside the changed region keeps its id
// and cells; a structure built afresh finds every frontier cell of a component large enough.
TEST(FrontierStructure, KeepsClustersFromScanToScanAndFindsEveryLargeComponent) {
  mapping::MapParams mp;
  mp.max_range = 20.0;
  mapping::OccupancyMap map(mp);
  const Eigen::AlignedBox3d box(Vector3d(-8, -6, 0), Vector3d(6, 6, 8));
  mapping::FrontierTracker tracker(map, box);
  mapping::FrontierStructureParams params;
  params.min_cluster_cells = 20;
  mapping::FrontierStructure fis(params);
  std::map<std::uint64_t, std::vector<Vector3d>> before;
  std::size_t kept = 0, removed = 0, rebuilt = 0;
  for (const auto& s : mapping::test::flight(8, 4)) {
    map.insertScan(s);
    const auto changes = fis.update(map, tracker);
    rebuilt += changes.rebuilt;
    removed += changes.removed.size();
    std::set<Key> seen;
    for (const auto& c : fis.clusters()) {
      ASSERT_GT(c.cells.size(), params.min_cluster_cells);
      for (const Vector3d& p : c.cells) {
        ASSERT_TRUE(tracker.isFrontier(p)) << "cluster " << c.id;
        ASSERT_GE(p.z(), box.min().z() + params.min_height_m);
        ASSERT_TRUE(seen.insert(keyOf(p, map.resolution())).second) << "a cell in two clusters";
      }
      for (const Vector3d& f : c.filtered) ASSERT_LE((f - c.centroid).head<2>().norm(), params.max_cluster_radius_xy_m);
      const auto old = before.find(c.id);
      if (old != before.end()) {
        EXPECT_EQ(old->second, c.cells) << "a kept cluster is unchanged";
        ++kept;
      }
    }
    for (const std::uint64_t id : changes.removed) EXPECT_EQ(fis.find(id), nullptr);
    before.clear();
    for (const auto& c : fis.clusters()) before[c.id] = c.cells;
  }
  EXPECT_EQ(rebuilt, 1u) << "only the first update searches the whole box";
  EXPECT_GT(kept, 10u);
  EXPECT_GT(removed, 0u);

  // Afresh: the frontier cells above the floor margin, in 26-connected components of more
  // than min_cluster_cells, are exactly the clusters' cells.
  mapping::FrontierStructure fresh(params);
  fresh.update(map, tracker);
  std::set<Key> in_clusters;
  for (const auto& c : fresh.clusters())
    for (const Vector3d& p : c.cells) in_clusters.insert(keyOf(p, map.resolution()));
  std::set<Key> expected;
  for (const auto& component : tracker.clusters(map)) {
    std::vector<Vector3d> high;
    for (const Vector3d& p : component.cells)
      if (p.z() >= box.min().z() + params.min_height_m) high.push_back(p);
    // A component cut by the floor margin may fall apart; those parts are few and small here.
    if (high.size() > 3 * params.min_cluster_cells)
      for (const Vector3d& p : high) expected.insert(keyOf(p, map.resolution()));
  }
  ASSERT_FALSE(expected.empty());
  for (const Key& k : expected) ASSERT_EQ(in_clusters.count(k), 1u);
}

TEST(FrontierStructure, ChangedRegionBoundsTheChangesAndSaysWhenTheLogIsGone) {
  mapping::MapParams mp;
  mp.change_log_capacity = 100;
  mapping::OccupancyMap map(mp);
  const auto scans = mapping::test::flight(3, 2);
  map.insertScan(scans[0]);
  const std::uint64_t after_first = map.revision();
  EXPECT_FALSE(mapping::changedRegion(map, 0)) << "100 entries do not reach back to the empty map";
  const auto none = mapping::changedRegion(map, after_first);
  ASSERT_TRUE(none);
  EXPECT_TRUE(none->isEmpty());
  mapping::Scan one;
  one.origin = Vector3d(0, 30, 30);  // where the first scan saw nothing
  one.hits = {Vector3d(1, 30, 30)};
  map.insertScan(one);
  const auto region = mapping::changedRegion(map, after_first);
  ASSERT_TRUE(region);
  EXPECT_FALSE(region->isEmpty());
  EXPECT_TRUE(Eigen::AlignedBox3d(Vector3d(-0.5, 29.5, 29.5), Vector3d(1.5, 30.5, 30.5)).contains(*region));
}
