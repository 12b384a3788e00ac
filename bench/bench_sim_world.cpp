// sim_world speed: ray casting (the goal: >= 5M rays/s on the 2-core dev machine), full
// sensor sweeps, collision queries and world construction. Figures: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <random>

#include "sim_world/coverage.hpp"
#include "sim_world/sensor.hpp"
#include "sim_world/world.hpp"

namespace {

using Eigen::Vector3d;

/// Push-broom fans of 1081 beams from positions along a lawnmower line 12 m over the world.
std::vector<sim_world::RayQuery> hokuyoRays(const sim_world::World& w, int sweeps) {
  std::vector<sim_world::RayQuery> rays;
  for (int s = 0; s < sweeps; ++s) {
    const Vector3d o(-28.0 + 56.0 * s / sweeps, 8.0 * std::sin(0.3 * s), w.homePosition().z() + 12.0);
    for (int i = 0; i < 1081; ++i) {
      const double a = (-135.0 + 0.25 * i) * M_PI / 180.0;
      rays.push_back({o, Vector3d(0.0, std::sin(a), -std::cos(a)), 30.0});
    }
  }
  return rays;
}

void BM_RaycastBatch(benchmark::State& state, const char* world) {
  const sim_world::World w = sim_world::World::procedural(world, 1);
  const auto rays = hokuyoRays(w, 200);
  const auto threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(w.raycast(rays, threads));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(rays.size()));
  state.counters["threads"] = threads;
}
// Wall-clock rate (what a mission sees) and the rate per second of the process's CPU time
// over all its threads (what each core gives; on a busy shared machine the honest figure).
BENCHMARK_CAPTURE(BM_RaycastBatch, urban, "urban")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RaycastBatch, forest, "forest")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RaycastBatch, industrial, "industrial")->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RaycastBatch, urban_cpu, "urban")->Arg(2)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RaycastBatch, forest_cpu, "forest")->Arg(2)->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);

void BM_Hokuyo2DSweep(benchmark::State& state) {
  const sim_world::World w = sim_world::World::procedural("urban", 1);
  const sim_world::Hokuyo2D s;
  const Vector3d a(-28, -20, 12), b(28, 20, 12);
  const sim_world::Trajectory t({{a, 0.0, 0.0}, {b, 0.0, 30.0}});
  std::mt19937 rng(1);
  double t0 = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.scan(w, t, t0, rng));
    t0 = t0 > 29.0 ? 0.0 : t0 + 1.0 / s.rateHz();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.beamCount()));
}
BENCHMARK(BM_Hokuyo2DSweep)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Hokuyo2DSweep)->Name("BM_Hokuyo2DSweep_cpu")->MeasureProcessCPUTime()->Unit(benchmark::kMicrosecond);

void BM_Collides(benchmark::State& state) {
  const sim_world::World w = sim_world::World::procedural("industrial", 1);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-30, 30), h(0.5, 30);
  std::vector<Vector3d> p(4096);
  for (auto& q : p) q = Vector3d(u(rng), u(rng), h(rng));
  std::size_t i = 0, hits = 0;
  for (auto _ : state) hits += w.collides(p[i++ & 4095], 0.5);
  benchmark::DoNotOptimize(hits);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Collides);

void BM_BuildWorld(benchmark::State& state, const char* world) {
  for (auto _ : state) benchmark::DoNotOptimize(sim_world::World::procedural(world, 1));
}
BENCHMARK_CAPTURE(BM_BuildWorld, urban, "urban")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BuildWorld, forest, "forest")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BuildWorld, quarry, "quarry")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BuildWorld, town, "town")->Unit(benchmark::kMillisecond);

// The ground truth a flight measures coverage against (surface samples, their lookup grid and
// the box's voxels), at the mission's defaults and at the survey settings of
// bench/explore_town.yaml: its build time, and its size in the counters.
void BM_GroundTruth(benchmark::State& state, const char* world, double per_m2, double voxel_m) {
  const sim_world::World w = sim_world::World::procedural(world, 1);
  sim_world::CoverageParams p;
  p.samples_per_m2 = per_m2;
  p.voxel_size = voxel_m;
  std::size_t samples = 0, voxels = 0, bytes = 0;
  for (auto _ : state) {
    const sim_world::Coverage c(w, p);
    samples = c.samples().size();
    voxels = c.voxelCentres().size();
    bytes = c.memoryBytes();
  }
  state.counters["samples"] = double(samples);
  state.counters["voxels"] = double(voxels);
  state.counters["MiB"] = double(bytes) / 1048576.0;
}
BENCHMARK_CAPTURE(BM_GroundTruth, urban_default, "urban", 10.0, 0.5)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_GroundTruth, town_default, "town", 10.0, 0.5)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_GroundTruth, town_survey, "town", 2.0, 2.0)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
