#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "mapping/cloud_io.hpp"
#include "mapping/occupancy_map.hpp"
#include "scan_fixtures.hpp"

using mapping::Occupancy;
using mapping::OccupancyMap;

namespace {

mapping::MapParams params(double max_range = 30.0, int threads = 0) {
  mapping::MapParams p;
  p.max_range = max_range;
  p.no_return_clear_range = std::max(0.0, max_range);
  p.threads = threads;
  p.min_beams_per_thread = 64;  // make the small test scans use the threads
  p.pin_after_hit_scans = 0;    // OctoMap's rule, which the equality tests compare with
  return p;
}

/// OctoMap's own insertion, configured as the map is.
octomap::OcTree referenceTree(const mapping::MapParams& p) {
  octomap::OcTree t(p.resolution);
  t.setProbHit(p.prob_hit);
  t.setProbMiss(p.prob_miss);
  t.setClampingThresMin(p.clamp_min);
  t.setClampingThresMax(p.clamp_max);
  t.setOccupancyThres(p.occupancy_threshold);
  return t;
}

void insertReference(octomap::OcTree& t, const mapping::Scan& s, double max_range) {
  octomap::Pointcloud cloud;
  for (const auto& h : s.hits) cloud.push_back(float(h.x()), float(h.y()), float(h.z()));
  for (const auto& m : s.misses) cloud.push_back(float(m.x()), float(m.y()), float(m.z()));
  t.insertPointCloud(cloud, octomap::point3d(float(s.origin.x()), float(s.origin.y()), float(s.origin.z())),
                     max_range);
}

/// Same structure (every node, pruned or not, at the same key and depth) and the same
/// log-odds bit for bit.
void expectSameTree(const octomap::OcTree& ours, const octomap::OcTree& ref) {
  ASSERT_EQ(ours.size(), ref.size());
  ASSERT_EQ(ours.getNumLeafNodes(), ref.getNumLeafNodes());
  auto a = ours.begin_tree(), b = ref.begin_tree();
  std::size_t differing = 0;
  for (; a != ours.end_tree() && b != ref.end_tree(); ++a, ++b) {
    if (a.getKey() != b.getKey() || a.getDepth() != b.getDepth() || a->getLogOdds() != b->getLogOdds()) {
      if (++differing < 5) ADD_FAILURE() << "node differs at " << a.getCoordinate() << " depth " << a.getDepth();
    }
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_TRUE(ours == ref);
}

std::string tempPath(const std::string& name) { return ::testing::TempDir() + "mapping_" + name; }

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

}  // namespace

TEST(OccupancyMap, RayClearsFreeSpaceAndMarksItsHit) {
  mapping::OccupancyMap map(0.25);
  mapping::Scan scan;
  scan.origin = {0.0, 0.0, 10.0};
  scan.hits = {{0.0, 0.0, 0.1}, {4.0, 0.0, 0.1}};
  map.insertScan(scan);
  EXPECT_EQ(map.occupancy({0.0, 0.0, 0.1}), Occupancy::Occupied);
  EXPECT_EQ(map.occupancy({0.0, 0.0, 5.0}), Occupancy::Free);
  EXPECT_EQ(map.occupancy({2.0, 0.0, 5.05}), Occupancy::Free);
  EXPECT_EQ(map.occupancy({-5.0, -5.0, 5.0}), Occupancy::Unknown);
  EXPECT_FALSE(map.isKnown({-5.0, -5.0, 5.0}));
  EXPECT_TRUE(map.isKnown({0.0, 0.0, 5.0}));
}

// A scaffold pole 8 cm thick stands in a 25 cm cell, 3 m in front of a wall. The first scans
// hit the pole; the later ones pass beside it through its cell to the wall.
TEST(OccupancyMap, AThinStructureHitInEnoughScansIsNotErasedByBeamsPassingBesideIt) {
  const Eigen::Vector3d pole(3.125, 0.125, 2.125), sensor(0.0, 0.125, 2.125);
  auto scanToward = [&](double dy) {  // a beam toward the wall x = 6 through the pole's cell
    mapping::Scan s;
    s.origin = sensor;
    const Eigen::Vector3d through = pole + Eigen::Vector3d(0, dy, 0);
    s.hits.push_back(sensor + (through - sensor) * (6.0 / through.x()));
    return s;
  };
  mapping::Scan hit, double_hit;  // one beam on the pole; two beams on it in one scan
  hit.origin = double_hit.origin = sensor;
  hit.hits = {pole - Eigen::Vector3d(0.04, 0, 0)};
  double_hit.hits = {hit.hits[0], pole - Eigen::Vector3d(0.03, 0.03, 0)};
  struct Case {
    int pin_after;
    std::vector<mapping::Scan> hitting;
    Occupancy after;
  };
  for (const Case& c : {Case{0, {hit, hit, hit}, Occupancy::Free}, Case{1, {hit}, Occupancy::Occupied},
                        Case{2, {double_hit}, Occupancy::Free}, Case{2, {hit, hit}, Occupancy::Occupied}}) {
    SCOPED_TRACE("pin_after_hit_scans " + std::to_string(c.pin_after) + ", " +
                 std::to_string(c.hitting.size()) + " scans hit it");
    mapping::MapParams p;
    p.pin_after_hit_scans = c.pin_after;
    OccupancyMap map(p);
    for (const mapping::Scan& s : c.hitting) map.insertScan(s);
    for (int k = 0; k < 12; ++k) map.insertScan(scanToward(k % 2 ? 0.09 : -0.09));
    EXPECT_EQ(map.occupancy(pole), c.after);
    // The wall behind stays occupied and the space before the pole free either way.
    EXPECT_EQ(map.occupancy(scanToward(0.09).hits[0]), Occupancy::Occupied);
    EXPECT_EQ(map.occupancy({1.5, 0.125, 2.125}), Occupancy::Free);
  }
}

TEST(OccupancyMap, RejectsBadParameters) {
  EXPECT_THROW(mapping::OccupancyMap(0.0), std::invalid_argument);
  EXPECT_THROW(mapping::OccupancyMap(-1.0), std::invalid_argument);
  mapping::MapParams p;
  p.prob_hit = 0.4;
  EXPECT_THROW(mapping::OccupancyMap{p}, std::invalid_argument);
  p = {};
  p.box_min = {1, 0, 0};
  p.box_max = {0, 1, 1};
  EXPECT_THROW(mapping::OccupancyMap{p}, std::invalid_argument);
}

// The documented tolerance is zero: the same tree as OctoMap's insertPointCloud, node for
// node, log-odds bit for bit, over a flight long enough to clamp and prune cells.
TEST(OccupancyMap, EqualsOctomapInsertPointCloud) {
  for (int threads : {1, 3}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    const mapping::MapParams p = params(30.0, threads);
    OccupancyMap map(p);
    octomap::OcTree ref = referenceTree(p);
    for (const mapping::Scan& s : mapping::test::flight(8, 7)) {
      map.insertScan(s);
      insertReference(ref, s, p.max_range);
    }
    // Repeated scans from one place saturate (clamp) cells and prune them.
    const mapping::Scan still = mapping::test::fanScan({0, 0, 3}, 0.3, 0.0, 40.0);
    for (int k = 0; k < 8; ++k) {
      map.insertScan(still);
      insertReference(ref, still, p.max_range);
    }
    expectSameTree(map.tree(), ref);
  }
}

TEST(OccupancyMap, UnlimitedRangeEqualsOctomapToo) {
  mapping::MapParams p = params(-1.0, 2);
  p.no_return_clear_range = 0.0;  // OctoMap would mark misses occupied: leave them out
  OccupancyMap map(p);
  octomap::OcTree ref = referenceTree(p);
  for (mapping::Scan s : mapping::test::flight(5, 3)) {
    map.insertScan(s);
    s.misses.clear();
    insertReference(ref, s, -1.0);
  }
  expectSameTree(map.tree(), ref);
}

TEST(OccupancyMap, NoReturnBeamsClearUpToTheirLimitAndNeverMarkOccupied) {
  mapping::MapParams p;
  p.no_return_clear_range = 10.0;
  OccupancyMap map(p);
  mapping::Scan s;
  s.origin = {0.1, 0.1, 0.1};
  s.misses = {{5.1, 0.1, 0.1}, {0.1, 40.1, 0.1}};
  const auto stats = map.insertScan(s);
  EXPECT_EQ(stats.occupied_cells, 0u);
  EXPECT_EQ(map.occupancy({2.6, 0.1, 0.1}), Occupancy::Free);
  EXPECT_NE(map.occupancy({5.1, 0.1, 0.1}), Occupancy::Occupied);
  EXPECT_EQ(map.occupancy({0.1, 9.6, 0.1}), Occupancy::Free);
  EXPECT_EQ(map.occupancy({0.1, 12.0, 0.1}), Occupancy::Unknown);  // beyond the clear range
  for (auto it = map.tree().begin_leafs(); it != map.tree().end_leafs(); ++it)
    EXPECT_FALSE(map.tree().isNodeOccupied(*it)) << it.getCoordinate();

  p.no_return_clear_range = 0.0;  // misses ignored
  OccupancyMap none(p);
  none.insertScan(s);
  EXPECT_EQ(none.tree().size(), 0u);
}

TEST(OccupancyMap, HitsBeyondMaxRangeOnlyClear) {
  mapping::MapParams p;
  p.max_range = 5.0;
  OccupancyMap map(p);
  mapping::Scan s;
  s.origin = {0.1, 0.1, 0.1};
  s.hits = {{20.1, 0.1, 0.1}};
  map.insertScan(s);
  EXPECT_EQ(map.occupancy({3.1, 0.1, 0.1}), Occupancy::Free);
  EXPECT_EQ(map.occupancy({20.1, 0.1, 0.1}), Occupancy::Unknown);
}

// With a free range, a beam clears only its first metres; its hit still counts, and so does
// a no-return beam's clearing up to the free range.
TEST(OccupancyMap, FreeRangeLimitsClearingButNotHits) {
  mapping::MapParams p;
  p.free_range = 5.0;
  OccupancyMap map(p);
  mapping::Scan s;
  s.origin = {0.1, 0.1, 0.1};
  s.hits = {{20.1, 0.1, 0.1}};
  s.misses = {{0.1, 15.1, 0.1}};
  map.insertScan(s);
  EXPECT_EQ(map.occupancy({3.1, 0.1, 0.1}), Occupancy::Free);
  EXPECT_EQ(map.occupancy({10.1, 0.1, 0.1}), Occupancy::Unknown);
  EXPECT_EQ(map.occupancy({20.1, 0.1, 0.1}), Occupancy::Occupied);
  EXPECT_EQ(map.occupancy({0.1, 4.1, 0.1}), Occupancy::Free);
  EXPECT_EQ(map.occupancy({0.1, 8.1, 0.1}), Occupancy::Unknown);
  p.free_range = std::nan("");
  EXPECT_THROW(OccupancyMap{p}, std::invalid_argument);
}

TEST(OccupancyMap, PerBeamOriginsClearEachBeamsOwnRay) {
  OccupancyMap map(params());
  mapping::Scan s;
  s.origin = {100, 100, 100};  // unused: every beam has its origin
  s.hits = {{0.1, 0.1, 0.1}, {10.1, 0.1, 0.1}};
  s.hit_origins = {{0.1, 0.1, 5.1}, {10.1, 0.1, 5.1}};
  s.misses = {{20.1, 0.1, 0.1}};
  s.miss_origins = {{20.1, 0.1, 5.1}};
  map.insertScan(s);
  for (double x : {0.1, 10.1}) {
    EXPECT_EQ(map.occupancy({x, 0.1, 0.1}), Occupancy::Occupied) << x;
    EXPECT_EQ(map.occupancy({x, 0.1, 3.1}), Occupancy::Free) << x;
  }
  EXPECT_EQ(map.occupancy({20.1, 0.1, 3.1}), Occupancy::Free);
  EXPECT_EQ(map.occupancy({5.1, 0.1, 3.1}), Occupancy::Unknown);
  EXPECT_EQ(map.occupancy({50.1, 50.1, 50.1}), Occupancy::Unknown);

  s.hit_origins.pop_back();
  EXPECT_THROW(map.insertScan(s), std::invalid_argument);
}

TEST(OccupancyMap, RevisionAndChangedLeavesTrackEveryChange) {
  OccupancyMap map(params());
  EXPECT_EQ(map.revision(), 0u);
  std::vector<mapping::LeafChange> heard;
  std::uint64_t heard_revision = 0;
  map.setChangeListener([&](std::uint64_t r, const std::vector<mapping::LeafChange>& c) {
    heard_revision = r;
    heard.insert(heard.end(), c.begin(), c.end());
  });
  mapping::Scan s;
  s.origin = {0.1, 0.1, 3.1};
  s.hits = {{0.1, 0.1, 0.1}};
  const auto stats = map.insertScan(s);
  EXPECT_EQ(map.revision(), 1u);
  EXPECT_EQ(heard_revision, 1u);
  EXPECT_EQ(stats.changed_leaves, stats.free_cells + stats.occupied_cells);  // all were unknown
  std::vector<mapping::LeafChange> changes;
  ASSERT_TRUE(map.changesSince(0, changes));
  ASSERT_EQ(changes.size(), heard.size());
  std::size_t occupied = 0;
  for (const auto& c : changes) {
    EXPECT_EQ(c.before, Occupancy::Unknown);
    EXPECT_EQ(map.occupancy(map.keyToCoord(c.key)), c.after);
    occupied += c.after == Occupancy::Occupied;
  }
  EXPECT_EQ(occupied, 1u);

  // A second identical scan changes values but no class: new revision, no new changes.
  map.insertScan(s);
  EXPECT_EQ(map.revision(), 2u);
  changes.clear();
  ASSERT_TRUE(map.changesSince(1, changes));
  EXPECT_TRUE(changes.empty());

  // A beam through the occupied cell turns it free after enough misses.
  mapping::Scan through;
  through.origin = {0.1, 0.1, 3.1};
  through.hits = {{0.1, 0.1, -3.1}};
  while (map.occupancy({0.1, 0.1, 0.1}) == Occupancy::Occupied) map.insertScan(through);
  changes.clear();
  ASSERT_TRUE(map.changesSince(2, changes));
  bool flipped = false;
  for (const auto& c : changes)
    flipped |= c.before == Occupancy::Occupied && c.after == Occupancy::Free &&
               map.keyToCoord(c.key).isApprox(map.keyToCoord(map.tree().coordToKey(0.1, 0.1, 0.1)));
  EXPECT_TRUE(flipped);

  // Saturated cells: an identical insertion changes nothing, the revision stays.
  for (int k = 0; k < 20; ++k) map.insertScan(through);
  const std::uint64_t r = map.revision();
  map.insertScan(through);
  EXPECT_EQ(map.revision(), r);
}

TEST(OccupancyMap, ChangeLogReportsWhenItNoLongerReachesBack) {
  mapping::MapParams p = params();
  p.change_log_capacity = 8;
  OccupancyMap map(p);
  for (const mapping::Scan& s : mapping::test::flight(2, 1)) map.insertScan(s);
  std::vector<mapping::LeafChange> changes;
  EXPECT_FALSE(map.changesSince(0, changes));
  EXPECT_TRUE(map.changesSince(map.revision(), changes));
  EXPECT_TRUE(changes.empty());
}

TEST(OccupancyMap, BoxLimitsConfineEveryUpdate) {
  mapping::MapParams p = params();
  p.box_min = {-5, -5, 0};
  p.box_max = {5, 5, 4};
  OccupancyMap map(p);
  for (const mapping::Scan& s : mapping::test::flight(4, 2)) map.insertScan(s);
  ASSERT_GT(map.tree().getNumLeafNodes(), 0u);
  const double half = map.resolution() / 2;
  for (auto it = map.tree().begin_leafs(); it != map.tree().end_leafs(); ++it) {
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    EXPECT_TRUE((c.array() >= p.box_min.array() - half).all() && (c.array() <= p.box_max.array() + half).all())
        << c.transpose();
  }
}

TEST(OccupancyMap, BeamsBeyondTheKeyRangeAreAClearError) {
  OccupancyMap map(params(-1.0));
  mapping::Scan s;
  s.hits = {{1e5, 0, 0}};
  try {
    map.insertScan(s);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("key range"), std::string::npos) << e.what();
  }
  EXPECT_EQ(map.tree().size(), 0u);  // nothing half-inserted
  EXPECT_THROW(map.insertOccupiedOnly(std::vector<Eigen::Vector3d>{{0, -9000, 0}}), std::invalid_argument);
}

TEST(OccupancyMap, NonFinitePointsAreDroppedAndCounted) {
  OccupancyMap map(params());
  mapping::Scan s;
  s.hits = {{NAN, 0, 0}, {1, INFINITY, 0}, {1.1, 0.1, 0.1}};
  const auto stats = map.insertScan(s);
  EXPECT_EQ(stats.dropped_non_finite, 2u);
  EXPECT_EQ(stats.beams, 1u);
  EXPECT_EQ(map.occupancy({1.1, 0.1, 0.1}), Occupancy::Occupied);
}

TEST(OccupancyMap, OccupiedOnlyInsertionClearsNothing) {
  OccupancyMap map(params());
  const std::vector<Eigen::Vector3f> pts = {{0.1f, 0.1f, 0.1f}, {0.12f, 0.1f, 0.1f}, {3.1f, 0.1f, 0.1f}, {NAN, 0, 0}};
  const auto stats = map.insertOccupiedOnly(pts);
  EXPECT_EQ(stats.occupied_cells, 2u);
  EXPECT_EQ(stats.dropped_non_finite, 1u);
  EXPECT_EQ(map.tree().getNumLeafNodes(), 2u);
  EXPECT_EQ(map.occupancy({0.1, 0.1, 0.1}), Occupancy::Occupied);
  EXPECT_EQ(map.occupancy({1.6, 0.1, 0.1}), Occupancy::Unknown);
}

TEST(OccupancyMap, SavesAndLoadsBtAndOt) {
  OccupancyMap map(params());
  for (const mapping::Scan& s : mapping::test::flight(3, 5)) map.insertScan(s);
  for (const char* ext : {".bt", ".ot"}) {
    const std::string path = tempPath(std::string("map") + ext);
    map.save(path);
    const OccupancyMap back = OccupancyMap::load(path);
    EXPECT_DOUBLE_EQ(back.resolution(), map.resolution());
    std::size_t compared = 0;
    for (auto it = map.tree().begin_leafs(); it != map.tree().end_leafs(); ++it, ++compared) {
      const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
      ASSERT_EQ(back.occupancy(c), map.occupancy(c)) << ext << " at " << c.transpose();
    }
    EXPECT_GT(compared, 1000u);
    std::vector<mapping::LeafChange> changes;
    EXPECT_FALSE(back.changesSince(0, changes));  // loaded: resynchronise from the tree
    if (std::string(ext) == ".ot") expectSameTree(back.tree(), map.tree());
  }
}

TEST(OccupancyMap, MalformedMapFilesAreClearErrors) {
  OccupancyMap map(params());
  map.insertScan(mapping::test::fanScan({0, 0, 3}, 0.0, 0.0, 40.0));
  const std::string good = tempPath("good.bt");
  map.save(good);
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto expectError = [](const std::string& path, const std::string& what) {
    try {
      OccupancyMap::load(path);
      ADD_FAILURE() << path << ": no error";
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  };
  const std::string truncated = tempPath("truncated.bt");
  writeBytes(truncated, bytes.substr(0, bytes.size() - 40));
  expectError(truncated, "truncated");
  const std::string lying = tempPath("lying.bt");
  std::string l = bytes;
  l.replace(l.find("size ") + 5, 1, "9");
  writeBytes(lying, l);
  expectError(lying, "header says");
  const std::string garbage = tempPath("garbage.bt");
  std::string g = bytes.substr(0, bytes.find("data\n") + 5) + std::string(4000, '\xff');
  writeBytes(garbage, g);
  expectError(garbage, "corrupt");
  const std::string notmap = tempPath("notmap.ot");
  writeBytes(notmap, "hello\n");
  expectError(notmap, "not an OctoMap");
  expectError(tempPath("missing.bt"), "cannot open");
  EXPECT_THROW(map.save(tempPath("map.txt")), std::runtime_error);
}

TEST(OccupancyMap, FromFileBuildsOccupiedOnlyMapsFromCloudsAndRejectsFarOnes) {
  const std::string cloud = tempPath("cloud.ply");
  mapping::saveCloud(cloud, {{0.1f, 0.1f, 0.1f}, {2.1f, 0.1f, 0.1f}});
  const OccupancyMap map = OccupancyMap::fromFile(cloud, params());
  EXPECT_EQ(map.occupancy({0.1, 0.1, 0.1}), Occupancy::Occupied);
  EXPECT_EQ(map.occupancy({1.1, 0.1, 0.1}), Occupancy::Unknown);  // nothing cleared
  EXPECT_EQ(map.tree().getNumLeafNodes(), 2u);

  const std::string bt = tempPath("from_file.bt");
  map.save(bt);
  EXPECT_EQ(OccupancyMap::fromFile(bt).occupancy({2.1, 0.1, 0.1}), Occupancy::Occupied);

  const std::string far = tempPath("far.xyz");
  // Wider than the key range (+-8192 m at 0.25 m) even about its centre: +-8500 m.
  mapping::saveCloud(far, {{0.f, 0.f, 0.f}, {17000.f, 0.f, 0.f}});
  try {
    OccupancyMap::fromFile(far, params());
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(far, 0), 0u) << msg;
    EXPECT_NE(msg.find("key range"), std::string::npos) << msg;
  }
}
