#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "grid.hpp"

static void BM_LinearCellIndex(benchmark::State& state) {
  const nbv::GridGeometry g{{-32.f, -32.f, 0.f}, {0.5f, 0.5f, 0.5f}, {128, 128, 64}};
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-32.f, 32.f);
  std::vector<float> xyz(3 * state.range(0));
  for (float& v : xyz) v = u(rng);
  for (auto _ : state) {
    std::uint32_t acc = 0;
    for (std::size_t i = 0; i < xyz.size(); i += 3) {
      acc ^= g.linearIndex(g.cellOf(xyz[i], xyz[i + 1], xyz[i + 2]));
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_LinearCellIndex)->Arg(1 << 16);
