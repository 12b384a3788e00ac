#pragma once
// A box larger than the paper's, simulated in tiles (tiling.hpp) behind the one generator
// interface: each tile a backend's generator over its own box, run when new colliders reached
// it, its core's gain cells kept; the gaps ranked over all tiles at once.
#include <memory>

#include "generator_base.hpp"

namespace nbv::detail {

/// `backend` resolved (Cpu or Cuda); the box must be tiled (isTiled).
std::unique_ptr<NbvGenerator> makeTiledGenerator(Backend backend, const SimulationParams& params, const Box& box);

/// What a tiled box holds at most at once: the tiles in flight (the largest tile's tables,
/// times the CPU's workers; one tile on the GPU) and the colliders (kept once for the whole box
/// and once more per tile whose box they lie in).
MemoryEstimate estimateTiledMemory(const SimulationParams& params, const Box& box, std::size_t colliders,
                                   Backend backend);

}  // namespace nbv::detail
