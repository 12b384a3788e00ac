// mapping: scan insertion (OccupancyMap::insertScan against OctoMap's own insertPointCloud on
// the same simulated 1081-beam fans), frontier extraction, cloud fusion. Figures in
// docs/benchmarks.md, section "mapping".
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <memory>
#include <optional>
#include <vector>

#include "../tests/mapping/scan_fixtures.hpp"
#include "mapping/frontiers.hpp"
#include "mapping/fused_cloud.hpp"
#include "mapping/occupancy_map.hpp"

namespace {

// A 30-scan flight: overlapping fans, so later scans update cells earlier ones created.
const std::vector<mapping::Scan>& scans() {
  static const std::vector<mapping::Scan> s = mapping::test::flight(30, 11, 40.0);
  return s;
}

std::size_t beams() {
  std::size_t n = 0;
  for (const auto& s : scans()) n += s.hits.size() + s.misses.size();
  return n;
}

mapping::MapParams params(int threads) {
  mapping::MapParams p;
  p.max_range = 30.0;
  p.no_return_clear_range = 30.0;
  p.threads = threads;
  return p;
}

// Each iteration inserts the 30 scans into a fresh map (revisit 0) or into a map that has
// already seen them once (revisit 1: the vehicle flying over known ground).
// OctoMap's reference: hits and no-return end points in one cloud, cut at maxrange (the
// no-return points lie beyond it, so they only clear, as in insertScan: the same tree).
void BM_OctomapInsertPointCloud(benchmark::State& state) {
  std::vector<octomap::Pointcloud> clouds;
  for (const auto& s : scans()) {
    octomap::Pointcloud c;
    for (const auto& h : s.hits) c.push_back(float(h.x()), float(h.y()), float(h.z()));
    for (const auto& m : s.misses) c.push_back(float(m.x()), float(m.y()), float(m.z()));
    clouds.push_back(c);
  }
  const mapping::MapParams p = params(1);
  const bool revisit = state.range(0) != 0;
  const auto flyOver = [&](octomap::OcTree& tree) {
    for (std::size_t i = 0; i < clouds.size(); ++i) {
      const auto& o = scans()[i].origin;
      tree.insertPointCloud(clouds[i], octomap::point3d(float(o.x()), float(o.y()), float(o.z())), p.max_range);
    }
  };
  for (auto _ : state) {
    state.PauseTiming();  // building (revisit) and freeing the tree are not insertion
    auto tree = std::make_unique<octomap::OcTree>(p.resolution);
    if (revisit) flyOver(*tree);
    state.ResumeTiming();
    flyOver(*tree);
    benchmark::DoNotOptimize(tree->size());
    state.PauseTiming();
    tree.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(beams()));
}
BENCHMARK(BM_OctomapInsertPointCloud)->ArgName("revisit")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_OccupancyMapInsertScan(benchmark::State& state) {
  const mapping::MapParams p = params(int(state.range(1)));
  const bool revisit = state.range(0) != 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto map = std::make_unique<mapping::OccupancyMap>(p);
    if (revisit)
      for (const auto& s : scans()) map->insertScan(s);
    state.ResumeTiming();
    for (const auto& s : scans()) map->insertScan(s);
    benchmark::DoNotOptimize(map->tree().size());
    state.PauseTiming();
    map.reset();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(beams()));
}
BENCHMARK(BM_OccupancyMapInsertScan)
    ->ArgNames({"revisit", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Frontiers of a 64 x 64 x 32 m box at 0.25 m (2.1 M cells) over the flight's map.
void BM_FindFrontiers(benchmark::State& state) {
  mapping::OccupancyMap map(params(0));
  for (const auto& s : scans()) map.insertScan(s);
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-32, -32, 0), Eigen::Vector3d(32, 32, 32));
  std::size_t clusters = 0;
  for (auto _ : state) {
    clusters = mapping::findFrontiers(map, box).size();
    benchmark::DoNotOptimize(clusters);
  }
  state.counters["clusters"] = double(clusters);
}
BENCHMARK(BM_FindFrontiers)->Unit(benchmark::kMillisecond);

// The same box kept up to date by a FrontierTracker: the clusters after the flight's last
// scan, the tracker having seen the map after the one before (what a round of the frontier
// strategy costs, against findFrontiers from scratch above).
// Argument (mode) 1: the update alone (FrontierTracker::update), without clustering; 2: the
// update and the cells spread one per 16 m cube (FrontierTracker::spreadCells), as the particle
// strategy takes its frontier goals every round.
void BM_FrontierTrackerAfterOneScan(benchmark::State& state) {
  const int mode = int(state.range(0));
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-32, -32, 0), Eigen::Vector3d(32, 32, 32));
  std::size_t clusters = 0, cells = 0;
  // Made and freed while the timing is paused: freeing the tree and the grid costs more than
  // the update.
  std::unique_ptr<mapping::OccupancyMap> map;
  std::optional<mapping::FrontierTracker> tracker;
  for (auto _ : state) {
    state.PauseTiming();
    tracker.reset();
    map = std::make_unique<mapping::OccupancyMap>(params(0));
    for (std::size_t i = 0; i + 1 < scans().size(); ++i) map->insertScan(scans()[i]);
    tracker.emplace(*map, box);
    tracker->clusters(*map);
    map->insertScan(scans().back());
    state.ResumeTiming();
    if (mode == 1) {
      tracker->update(*map);
      continue;
    }
    if (mode == 2) {
      benchmark::DoNotOptimize(tracker->spreadCells(*map, 16.0, {{Eigen::Vector3d::Zero(), 4.0}}));
      continue;
    }
    const auto found = tracker->clusters(*map);
    clusters = found.size();
    cells = found.empty() ? 0 : found.front().size();
  }
  state.counters["clusters"] = double(clusters);
  state.counters["largest"] = double(cells);
}
BENCHMARK(BM_FrontierTrackerAfterOneScan)->ArgName("mode")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_FusedCloudInsert(benchmark::State& state) {
  for (auto _ : state) {
    mapping::FusedCloud cloud;
    for (const auto& s : scans()) cloud.insert(s.hits);
    benchmark::DoNotOptimize(cloud.takeNewColliderPoints().size());
  }
  std::size_t hits = 0;
  for (const auto& s : scans()) hits += s.hits.size();
  state.SetItemsProcessed(state.iterations() * std::int64_t(hits));
}
BENCHMARK(BM_FusedCloudInsert)->Unit(benchmark::kMillisecond);

}  // namespace
