// Planning benchmarks (docs/benchmarks.md, "planning"): FCL state and motion checks, and the
// issue's goal — paths to and order of 16 NBVs in a 64³ m urban-like map, ≤ 100 ms.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "../tests/planning/synthetic_world.hpp"
#include "planning/route_planner.hpp"
#include "planning/tour_order.hpp"

namespace {

/// Blocks of buildings (5–40 m tall) on streets in a 64 m cube, scanned from 12 points above
/// the streets (beams at most 30 degrees above the horizon: the sky stays unknown).
struct Urban {
  synthetic::World world{{-32, -32, 0}, {32, 32, 64}, {}};
  mapping::OccupancyMap map{0.25};
  std::vector<Eigen::Vector3d> origins;

  Urban() {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> h(5, 40), f(5, 9);
    for (double x = -28; x < 28; x += 14) {
      for (double y = -28; y < 28; y += 14) {
        const double sx = f(rng), sy = f(rng);
        world.obstacles.push_back({{x, y, 0}, {x + sx, y + sy, h(rng)}});
      }
    }
    for (double x : {-22.0, -8.0, 6.0}) {
      for (double y : {-22.0, -8.0, 6.0, 20.0}) origins.push_back({x + 5.5, y + 5.5, 12.0});
    }
    map = synthetic::scanWorld(world, origins, 40000, 0.25, 0.5);
  }
};

const Urban& urban() {
  static const Urban u;
  return u;
}

planning::PlanningParams params() {
  planning::PlanningParams p;
  p.box_min = urban().world.lo;
  p.box_max = urban().world.hi;
  return p;
}

std::vector<Eigen::Vector3d> freePoints(const mapping::CollisionModel& model, int n, unsigned seed) {
  const planning::PathPlanner planner(model, params());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-32, 32), uz(2, 20);
  std::vector<Eigen::Vector3d> out;
  while (int(out.size()) < n) {
    const Eigen::Vector3d p(u(rng), u(rng), uz(rng));
    if (planner.isValid(p)) out.push_back(p);
  }
  return out;
}

mapping::VehicleShape vehicle() { return {}; }  // r = 0.5 m + 0.3 m margin

mapping::UnknownPolicy policyOf(const benchmark::State& s) {
  return s.range(0) ? mapping::UnknownPolicy::Pessimistic : mapping::UnknownPolicy::Optimistic;
}

/// The timed loop of the state checks: 4096 poses in and around the urban box, in turn; the
/// share of them found free.
double checkPoses(benchmark::State& state, const mapping::CollisionModel& model, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-32, 32), uz(0, 40);
  std::vector<Eigen::Vector3d> pts(4096);
  for (auto& p : pts) p = {u(rng), u(rng), uz(rng)};
  std::size_t i = 0, free = 0;
  for (auto _ : state) free += model.isFree(pts[i++ & 4095]);
  return double(free) / double(state.iterations());
}

void BM_StateCheck(benchmark::State& state) {
  const mapping::CollisionModel model(urban().map, vehicle(), policyOf(state));
  state.counters["free_fraction"] = checkPoses(state, model, 1);
}
BENCHMARK(BM_StateCheck)->Arg(0)->Arg(1)->ArgName("pessimistic");

// The same checks from several threads on one model at once (pessimistic), as the goal
// searches of a round make them; its memo of complete subtrees is shared by every thread.
void BM_StateCheckSharedModel(benchmark::State& state) {
  static const mapping::CollisionModel model(urban().map, vehicle(), mapping::UnknownPolicy::Pessimistic);
  const double free = checkPoses(state, model, 1 + unsigned(state.thread_index()));
  state.counters["free_fraction"] = benchmark::Counter(free, benchmark::Counter::kAvgThreads);
}
BENCHMARK(BM_StateCheckSharedModel)->ThreadRange(1, 16)->UseRealTime();

void BM_SegmentCheck5m(benchmark::State& state) {
  const mapping::CollisionModel model(urban().map, vehicle(), policyOf(state));
  const auto starts = freePoints(model, 512, 2);
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0, 1);
  std::vector<Eigen::Vector3d> ends;
  for (const auto& s : starts) ends.push_back(s + 5.0 * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized());
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.isSegmentFree(starts[i & 511], ends[i & 511], 0.125));
    ++i;
  }
}
BENCHMARK(BM_SegmentCheck5m)->Arg(0)->Arg(1)->ArgName("pessimistic");

/// The goal: goals, all paths between the vehicle and 16 NBVs (2 threads), the
/// order and the timed route. Argument: the horizon (planning.flown_nbvs; 0 = the whole tour).
void BM_PlanRoute16Nbvs(benchmark::State& state) {
  planning::PlanningParams route_params = params();
  route_params.flown_nbvs = int(state.range(0));
  const mapping::CollisionModel model(urban().map, vehicle(), mapping::UnknownPolicy::Pessimistic);
  // The vehicle and 16 view positions it can reach (chosen before timing).
  const planning::PathPlanner planner(model, params());
  std::vector<Eigen::Vector3d> pts = freePoints(model, 1, 5);
  for (const Eigen::Vector3d& p : freePoints(model, 200, 6)) {
    if (pts.size() < 17 && planner.plan(pts[0], p)) pts.push_back(p);
  }
  std::vector<nbv::Viewpoint> nbvs;
  for (int i = 1; i <= 16; ++i) {
    nbv::Viewpoint v;
    v.rank = i;
    v.gain = 100.0 / i;
    v.view_position = pts[i].cast<float>();
    v.yaw = float(0.4 * i);
    v.gap = (pts[i] + 3.0 * Eigen::Vector3d(std::cos(v.yaw), std::sin(v.yaw), -0.5)).cast<float>();
    nbvs.push_back(v);
  }
  double goals_ms = 0, paths_ms = 0, order_ms = 0, flight = 0, kept = 0;
  for (auto _ : state) {
    const auto plan = planning::planRoute(model, pts[0], 0.0, nbvs, route_params);
    goals_ms += plan.timings.goals_ms, paths_ms += plan.timings.paths_ms, order_ms += plan.timings.order_ms;
    flight += plan.route.flight_time_s, kept += double(plan.order.size());
  }
  for (const auto& d : planning::planRoute(model, pts[0], 0.0, nbvs, route_params).dropped) {
    state.SetLabel("dropped " + std::to_string(d.rank) + ": " + d.reason);
  }
  const double n = double(state.iterations());
  state.counters["goals_ms"] = goals_ms / n;
  state.counters["paths_ms"] = paths_ms / n;
  state.counters["order_ms"] = order_ms / n;
  state.counters["flight_s"] = flight / n;
  state.counters["nbvs_in_route"] = kept / n;
}
BENCHMARK(BM_PlanRoute16Nbvs)->Arg(0)->Arg(1)->ArgName("flown_nbvs")->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

/// The order stage of a mission round: the vehicle and N goals over the 64 m box (straight
/// legs at 3 m/s), gains spread as the unknown in view spreads (20 to 3000 cells, log-uniform),
/// the particle strategy's drop ratio 0.5. Argument: N (a round has up to 15 NBVs and 12
/// frontier goals). Counters: goals kept and dropped.
void BM_OrderForGainRate(benchmark::State& state) {
  const int n = int(state.range(0));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-30, 30), uz(3, 25), lg(std::log(20.0), std::log(3000.0));
  std::vector<Eigen::Vector3d> at{{0, 0, 10}};
  std::vector<double> gains{0.0};
  for (int i = 0; i < n; ++i) at.emplace_back(u(rng), u(rng), uz(rng)), gains.push_back(std::exp(lg(rng)));
  Eigen::MatrixXd time(n + 1, n + 1);
  for (int a = 0; a <= n; ++a) {
    for (int b = 0; b <= n; ++b) time(a, b) = (at[a] - at[b]).norm() / 3.0;
  }
  const planning::PlanningParams p;
  std::size_t kept = 0, dropped_count = 0;
  for (auto _ : state) {
    std::vector<int> dropped;
    kept += planning::orderForGainRate(time, gains, 0.5, p.exact_order_max, p.order_restarts, p.seed, dropped).size();
    dropped_count += dropped.size();
  }
  state.counters["kept"] = double(kept) / double(state.iterations());
  state.counters["dropped"] = double(dropped_count) / double(state.iterations());
}
BENCHMARK(BM_OrderForGainRate)->Arg(8)->Arg(16)->Arg(27)->ArgName("goals")->Unit(benchmark::kMillisecond);

}  // namespace
