// The generator's factory and its memory estimate (Table I).
#include "nbv/generator.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "parallel/parallel_for.hpp"

#include "generator_base.hpp"
#include "tiled_generator.hpp"
#include "tiling.hpp"
#include "nbv/cuda_device.hpp"

namespace nbv {

MemoryEstimate estimateMemory(const SimulationParams& p, const Box& box, std::size_t colliders, Backend backend) {
  return detail::isTiled(p, box) ? detail::estimateTiledMemory(p, box, colliders, backend)
                                 : detail::estimateBoxMemory(p, box, colliders, backend);
}

namespace detail {

MemoryEstimate estimateBoxMemory(const SimulationParams& p, const Box& box, std::size_t colliders, Backend backend) {
  const Geometry g = makeGeometry(p, box);
  MemoryEstimate m;
  const std::size_t n = p.particle_count;
  m.particles = n * (2 * 3 * sizeof(Float4) + 4 * sizeof(std::uint32_t));
  m.colliders = colliders * (sizeof(Float4) + 4 * sizeof(std::uint32_t)) +
                std::size_t(g.hash.geom.dims[0]) * g.hash.geom.dims[1] * sizeof(ColumnSpan);
  m.hash_tables = std::size_t(g.hash.keyCount()) * 4 * sizeof(std::uint32_t);
  m.gain_grid = std::size_t(g.gain.cellCount()) * (sizeof(std::uint32_t) + 3 * sizeof(float));
  m.scratch = n * 2 * sizeof(std::uint32_t) + colliders * 2 * sizeof(std::uint32_t) +
              std::size_t(1 << 16) * sizeof(detail::CellGain) + (1 << 20);
  if (backend == Backend::Cuda && p.particle_count <= p.cell_list_max_particles) {
    m.cell_lists = kCellListSets * std::size_t(g.hash.keyCount()) * (kCellListCapacity + 1) * sizeof(std::uint32_t);
  }
  return m;
}

}  // namespace detail

double leastParticleSteps(const SimulationParams& p, const Box& box) {
  const double steps = p.fall_steps_factor > 0.f ? double(std::min(p.min_fall_steps, p.max_steps))
                       : p.max_time_ms > 0.0   ? 1.0
                                               : double(p.max_steps);
  if (!detail::isTiled(p, box)) return double(p.particle_count) * steps;
  double particles = 0.0;
  const std::vector<detail::TileBox> tiles = detail::tileLayout(p, box);
  for (std::size_t k = 0; k < tiles.size(); ++k)
    particles += detail::tileParams(p, tiles[k], std::uint32_t(k), 1).particle_count;
  return particles * steps;
}

void requireFeasibleRun(const SimulationParams& p, const Box& box, Backend backend) {
  validate(p, box);
  if (backend == Backend::Cuda || (backend == Backend::Auto && queryCudaDevice())) return;
  detail::requireTablesFit(estimateMemory(p, box, 0, Backend::Cpu), "particle.simulation: the particle tables over the box",
                           "a smaller box, a smaller tile_size_m, larger hash_cell_size_m or gain cells, or fewer "
                           "particle_count / cpu_threads");
  const double work = leastParticleSteps(p, box);
  const double limit = p.max_particle_steps_per_thread * parallel::threadCount(int(p.cpu_threads));
  if (work > limit) {
    const std::size_t tiles = std::max<std::size_t>(1, detail::tileLayout(p, box).size());
    std::ostringstream msg;
    msg.precision(3);
    msg << "particle.simulation: the plan's least particle work is " << work << " particle-steps (" << tiles
        << " tiles x particle_count " << p.particle_count << " per tile_size_m^2 x "
        << (p.fall_steps_factor > 0.f ? "min_fall_steps " : "max_steps ") << (p.fall_steps_factor > 0.f ? p.min_fall_steps : p.max_steps)
        << "), over max_particle_steps_per_thread " << p.max_particle_steps_per_thread << " x "
        << parallel::threadCount(int(p.cpu_threads)) << " CPU threads = " << limit
        << ": fewer particle_count, min_fall_steps or max_steps, a smaller box, or the cuda backend";
    throw std::runtime_error(msg.str());
  }
}

std::unique_ptr<NbvGenerator> NbvGenerator::create(Backend backend, const SimulationParams& params,
                                                   const Box& box) {
  validate(params, box);
  const bool device = queryCudaDevice().has_value();
  if (backend == Backend::Cuda && !device) {
    throw std::runtime_error(cudaBackendBuilt() ? "nbv: backend cuda asked for, but no CUDA device answers"
                                                : "nbv: backend cuda asked for, but this build has no CUDA backend (NBV_CUDA=OFF)");
  }
  const bool cuda = backend == Backend::Cuda || (backend == Backend::Auto && device);
  if (detail::isTiled(params, box)) return detail::makeTiledGenerator(cuda ? Backend::Cuda : Backend::Cpu, params, box);
#ifdef NBV_HAVE_CUDA
  if (cuda) return detail::makeCudaGenerator(params, box);
#endif
  return detail::makeCpuGenerator(params, box);
}

}  // namespace nbv
