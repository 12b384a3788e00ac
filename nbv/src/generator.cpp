// The generator's factory and its memory estimate (Table I).
#include "nbv/generator.hpp"

#include <stdexcept>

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
