// LAZ decode speed, points per second: file_formats::LazReader on one core (every record, or
// x, y, z and classification alone) and mapping::loadCloud (the chunks on every core, to
// float points). The files are named on the command line:
//   bench_laz [--benchmark_...] FILE.laz...
// docs/benchmarks.md has the figure and the laz-perf side (tests/file_formats/laz/lazperf.mjs).
#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "file_formats/laz.hpp"
#include "mapping/cloud_io.hpp"

namespace {

using file_formats::LasPointData;
using file_formats::LazReader;

struct LazFile {
  std::string path, bytes;
  LasPointData las;
};

template <class T>
T at(const std::string& b, std::size_t offset) {
  T v;
  std::memcpy(&v, b.data() + offset, sizeof v);
  return v;
}

LazFile readLaz(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  LazFile f{path, {std::istreambuf_iterator<char>(in), {}}, {}};
  const std::string& b = f.bytes;
  f.las = {at<std::uint16_t>(b, 94), at<std::uint32_t>(b, 100), at<std::uint32_t>(b, 96),
           std::uint8_t(std::uint8_t(b[104]) & 0x3F), at<std::uint16_t>(b, 105), at<std::uint32_t>(b, 107)};
  if (b[25] >= 4 && (f.las.point_count == 0 || f.las.point_format >= 6)) f.las.point_count = at<std::uint64_t>(b, 247);
  return f;
}

void setRate(benchmark::State& state, std::uint64_t points) {
  state.counters["points_per_s"] =
      benchmark::Counter(double(points), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["points"] = double(points);
}

void decodeRecords(benchmark::State& state, const LazFile& f) {
  const LazReader laz(f.path, f.bytes, f.las);
  std::vector<std::uint8_t> records(std::size_t(f.las.point_count) * f.las.record_length);
  for (auto _ : state) {
    for (std::size_t k = 0; k < laz.chunkCount(); ++k)
      laz.decodeRecords(k, records.data() + laz.chunkFirstPoint(k) * f.las.record_length);
    benchmark::DoNotOptimize(records.data());
  }
  setRate(state, f.las.point_count);
}

void decodePoints(benchmark::State& state, const LazFile& f) {
  const LazReader laz(f.path, f.bytes, f.las);
  std::vector<file_formats::LazPoint> points(std::size_t(f.las.point_count));
  for (auto _ : state) {
    for (std::size_t k = 0; k < laz.chunkCount(); ++k) laz.decodePoints(k, points.data() + laz.chunkFirstPoint(k));
    benchmark::DoNotOptimize(points.data());
  }
  setRate(state, f.las.point_count);
}

void loadCloud(benchmark::State& state, const LazFile& f) {
  for (auto _ : state) benchmark::DoNotOptimize(mapping::loadCloud(f.path).points.data());
  setRate(state, f.las.point_count);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_laz [--benchmark_...] FILE.laz...\n");
    return 2;
  }
  spdlog::set_level(spdlog::level::warn);
  static std::vector<LazFile> files;
  for (int i = 1; i < argc; ++i) files.push_back(readLaz(argv[i]));
  for (const LazFile& f : files) {
    const std::string name = std::filesystem::path(f.path).filename().string();
    benchmark::RegisterBenchmark(("LazRecords1Core/" + name).c_str(), decodeRecords, f)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("LazXyzClass1Core/" + name).c_str(), decodePoints, f)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("LoadCloudAllCores/" + name).c_str(), loadCloud, f)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
