#include "tiled_generator.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "nbv/cuda_device.hpp"
#include "parallel/parallel_for.hpp"
#include "tiling.hpp"

namespace nbv::detail {

namespace {

/// Particle positions kept per tile for particleSample().
constexpr std::size_t kSamplePerTile = 1024;

std::unique_ptr<GeneratorBase> makeBackend(Backend backend, const SimulationParams& params, const Box& box) {
#ifdef NBV_HAVE_CUDA
  if (backend == Backend::Cuda) return makeCudaGenerator(params, box);
#endif
  (void)backend;
  return makeCpuGenerator(params, box);
}

/// The CPU's workers over the tiles: cpu_threads, but no more than there are tiles to run.
std::uint32_t cpuWorkers(const SimulationParams& p, std::size_t tiles) {
  return static_cast<std::uint32_t>(std::max<std::size_t>(
      1, std::min<std::size_t>(tiles, std::size_t(parallel::threadCount(int(p.cpu_threads))))));
}

/// One tile's simulation and what it keeps of its last run.
struct Tile {
  TileBox layout;
  std::vector<Eigen::Vector3f> colliders;  ///< the kept colliders that lie in its box
  bool dirty = false;                      ///< colliders arrived since its last run
  bool ran = false;
  std::vector<CellGain> owned;       ///< its core's gain cells (indices on b's gain grid), best first
  std::vector<Eigen::Vector3f> sample;
  std::uint32_t steps = 0;
  bool converged = false;
  std::uint64_t gain_events = 0;
};

class TiledGenerator final : public NbvGenerator {
 public:
  TiledGenerator(Backend backend, const SimulationParams& params, const Box& box)
      : backend_(backend),
        params_(params),
        box_(box),
        geo_(makeGeometry(params, box)),
        colliders_(geo_.hash, colliderMinDistance(params), params.cpu_threads) {
    for (const TileBox& t : tileLayout(params, box)) tiles_.push_back(Tile{t, {}, false, false, {}, {}, 0, false, 0});
    if (backend == Backend::Cuda) {
      const auto device = queryCudaDevice();
      name_ = "cuda (" + (device ? device->name : std::string("no device")) + ")";
    } else {
      // Refused up front, with the figures, rather than at the first run of a tile.
      const MemoryEstimate need = estimateTiledMemory(params, box, 0, backend);
      const std::size_t free = availableHostMemory();
      if (free > 0 && need.total() > free) {
        std::ostringstream msg;
        msg << "nbv cpu: the tiles in flight need " << need.total() / 1048576 << " MiB (" << tiles_.size()
            << " tiles, " << cpuWorkers(params, tiles_.size()) << " at once) but the host has " << free / 1048576
            << " MiB available: use fewer cpu_threads, a smaller tile_size or larger hash_cell_size / gain cells";
        throw std::runtime_error(msg.str());
      }
    }
  }

  void addColliders(const std::vector<Eigen::Vector3f>& points) override {
    open_columns_.clear();
    for (const Float4& c : colliders_.add(points)) {
      const Eigen::Vector3f p(c.x, c.y, c.z);
      for (Tile& t : tiles_) {
        if ((p.head<2>().array() < t.layout.box.min.head<2>().array()).any() ||
            (p.head<2>().array() > t.layout.box.max.head<2>().array()).any())
          continue;
        t.colliders.push_back(p);
        t.dirty = true;
      }
    }
  }

  NbvResult run(const Eigen::Vector3f& vehicle_position) override {
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::size_t> due;
    for (std::size_t k = 0; k < tiles_.size(); ++k)
      if (tiles_[k].dirty) due.push_back(k);
    if (!params_.count_open_edges && open_columns_.empty()) open_columns_ = openColumns(geo_.gain, colliders_.points(), params_);
    runTiles(due);
    std::vector<CellGain> candidates;
    for (const Tile& t : tiles_) {
      const std::size_t k = std::min<std::size_t>(t.owned.size(), params_.candidate_cells);
      candidates.insert(candidates.end(), t.owned.begin(), t.owned.begin() + std::ptrdiff_t(k));
    }
    SimulationParams all = params_;
    all.candidate_cells = static_cast<std::uint32_t>(std::max<std::size_t>(1, candidates.size()));
    NbvResult result;
    result.viewpoints = placeViewpoints(rankGaps(std::move(candidates), all), params_, box_, colliders_, vehicle_position);
    result.steps = std::numeric_limits<int>::max();
    result.converged = true;
    for (const Tile& t : tiles_) {
      if (!t.ran) continue;
      result.steps = std::min(result.steps, static_cast<int>(t.steps));
      result.converged = result.converged && t.converged;
      result.gain_events += t.gain_events;
    }
    if (result.steps == std::numeric_limits<int>::max()) result.steps = 0, result.converged = false;
    result.backend = backendName();
    result.compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    result.device_bytes = deviceBytes();
    result.colliders = colliders_.size();
    result.tiles = static_cast<std::uint32_t>(tiles_.size());
    result.tiles_run = static_cast<std::uint32_t>(due.size());
    return result;
  }

  std::vector<std::pair<std::string, double>> runSteps(int steps) override {
    std::vector<std::pair<std::string, double>> sum;
    for (std::size_t k = 0; k < tiles_.size(); ++k) {
      if (tiles_[k].colliders.empty()) continue;
      const std::unique_ptr<GeneratorBase> g = makeTile(k, parallel::threadCount(int(params_.cpu_threads)));
      for (const auto& [stage, ms] : g->runSteps(steps)) {
        auto it = std::find_if(sum.begin(), sum.end(), [&](const auto& s) { return s.first == stage; });
        if (it == sum.end()) it = sum.insert(sum.end(), {stage, 0.0});
        it->second += ms;
      }
    }
    return sum;
  }

  std::string backendName() const override { return name_; }
  void setTileProgress(TileProgress progress) override { progress_ = std::move(progress); }
  std::size_t colliderCount() const override { return colliders_.size(); }
  std::size_t deviceBytes() const override {
    return estimateTiledMemory(params_, box_, colliders_.size(), backend_).total();
  }

  std::vector<GainCell> gainCells() const override {
    std::vector<GainCell> out;
    const GridGeometry& g = geo_.gain;
    const std::uint32_t nx = std::uint32_t(g.dims[0]), ny = std::uint32_t(g.dims[1]);
    for (const Tile& t : tiles_) {
      for (const CellGain& c : t.owned) {
        const std::uint32_t x = c.cell % nx, y = (c.cell / nx) % ny, z = c.cell / (nx * ny);
        out.push_back(GainCell{Eigen::Vector3f(g.origin[0] + (x + 0.5f) * g.cell[0], g.origin[1] + (y + 0.5f) * g.cell[1],
                                               g.origin[2] + (z + 0.5f) * g.cell[2]),
                               c.count});
      }
    }
    return out;
  }

  std::vector<Eigen::Vector3f> particleSample(std::size_t max_count) const override {
    std::vector<Eigen::Vector3f> all;
    for (const Tile& t : tiles_) all.insert(all.end(), t.sample.begin(), t.sample.end());
    std::vector<Eigen::Vector3f> out;
    const std::size_t stride = std::max<std::size_t>(1, all.size() / std::max<std::size_t>(1, max_count));
    for (std::size_t i = 0; i < all.size() && out.size() < max_count; i += stride) out.push_back(all[i]);
    return out;
  }

 private:
  std::unique_ptr<GeneratorBase> makeTile(std::size_t k, int threads) const {
    const Tile& t = tiles_[k];
    std::unique_ptr<GeneratorBase> g =
        makeBackend(backend_, tileParams(params_, t.layout, static_cast<std::uint32_t>(k), std::uint32_t(threads)), t.layout.box);
    g->addColliders(t.colliders);
    return g;
  }

  /// The due tiles: on the CPU several at once (each on its share of the threads), on the GPU
  /// one after another. Each starts from fresh particles and tables.
  void runTiles(const std::vector<std::size_t>& due) {
    const std::uint32_t workers = backend_ == Backend::Cuda ? 1u : cpuWorkers(params_, due.size());
    const int threads = std::max(1, parallel::threadCount(int(params_.cpu_threads)) / int(workers));
    std::vector<std::exception_ptr> failed(due.size());
    std::mutex reporting;
    std::size_t done = 0;
    parallel::parallelFor(due.size(), int(workers), [&](std::size_t i) {
      try {
        runTile(due[i], threads);
        if (progress_) {
          const std::lock_guard<std::mutex> lock(reporting);
          progress_(++done, due.size());
        }
      } catch (...) {
        failed[i] = std::current_exception();
      }
    });
    for (const std::exception_ptr& e : failed)
      if (e) std::rethrow_exception(e);
  }

  void runTile(std::size_t k, int threads) {
    const std::unique_ptr<GeneratorBase> g = makeTile(k, threads);
    const SimulatedRound round = g->simulateRound();
    Tile& t = tiles_[k];
    const GridGeometry& local = g->gainGrid();
    const std::uint32_t lx = std::uint32_t(local.dims[0]), ly = std::uint32_t(local.dims[1]);
    const std::uint32_t nx = std::uint32_t(geo_.gain.dims[0]), ny = std::uint32_t(geo_.gain.dims[1]);
    t.owned.clear();
    for (CellGain c : round.cells) {
      const int x = int(c.cell % lx) + t.layout.box_lo[0], y = int(c.cell / lx % ly) + t.layout.box_lo[1];
      const std::uint32_t z = c.cell / (lx * ly);
      if (x < t.layout.core_lo[0] || x >= t.layout.core_hi[0] || y < t.layout.core_lo[1] || y >= t.layout.core_hi[1])
        continue;
      c.cell = (z * ny + std::uint32_t(y)) * nx + std::uint32_t(x);
      t.owned.push_back(c);
    }
    if (!params_.count_open_edges) dropOpenColumns(t.owned, geo_.gain, open_columns_);
    std::sort(t.owned.begin(), t.owned.end(), [](const CellGain& a, const CellGain& b) {
      return a.count != b.count ? a.count > b.count : a.cell < b.cell;
    });
    t.sample = g->particleSample(kSamplePerTile);
    t.steps = round.steps;
    t.converged = round.converged;
    t.gain_events = round.gain_events;
    t.dirty = false;
    t.ran = true;
  }

  Backend backend_;
  SimulationParams params_;
  Box box_;
  Geometry geo_;         ///< b's own grids: the colliders' hash and the gain grid the tiles' cells are numbered on
  ColliderSet colliders_;  ///< every collider kept, for the view positions
  std::vector<Tile> tiles_;
  TileProgress progress_;
  std::vector<std::uint8_t> open_columns_;  ///< b's footprint on its gain grid (count_open_edges off)
  std::string name_;
};

}  // namespace

MemoryEstimate estimateTiledMemory(const SimulationParams& p, const Box& box, std::size_t colliders, Backend backend) {
  const std::vector<TileBox> tiles = tileLayout(p, box);
  MemoryEstimate largest;
  for (std::size_t k = 0; k < tiles.size(); ++k) {
    const MemoryEstimate m = estimateBoxMemory(tileParams(p, tiles[k], std::uint32_t(k), 1), tiles[k].box, 0, backend);
    if (m.total() > largest.total()) largest = m;
  }
  const std::size_t in_flight = backend == Backend::Cuda ? 1 : cpuWorkers(p, tiles.size());
  MemoryEstimate m;
  m.particles = in_flight * largest.particles;
  m.hash_tables = in_flight * largest.hash_tables;
  m.gain_grid = in_flight * largest.gain_grid;
  m.scratch = in_flight * largest.scratch;
  m.cell_lists = in_flight * largest.cell_lists;
  // Each kept collider: its Float4 and host-hash entry once, and a point per tile box it lies
  // in (two on average with the default overlap), plus the tiles' own hashes while in flight.
  const std::size_t per_collider = sizeof(Float4) + 2 * sizeof(std::uint32_t) + 2 * sizeof(Eigen::Vector3f);
  m.colliders = colliders * per_collider + in_flight * largest.colliders;
  return m;
}

std::unique_ptr<NbvGenerator> makeTiledGenerator(Backend backend, const SimulationParams& params, const Box& box) {
  return std::make_unique<TiledGenerator>(backend, params, box);
}

}  // namespace nbv::detail
