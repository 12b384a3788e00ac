#pragma once
// A box larger than the paper's, cut into tiles (SimulationParams::tile_size): the layout and
// what each tile's simulation is given.
#include <cstdint>
#include <vector>

#include "nbv/params.hpp"

namespace nbv::detail {

/// One tile: the core it answers for and the box it is simulated over (the core widened by
/// tile_overlap within b), both on b's gain grid: cell ranges [lo, hi) counted from b's
/// minimum corner in gain cells (x and y; z is b's whole height).
struct TileBox {
  int core_lo[2], core_hi[2];  ///< gain cells of the core
  int box_lo[2], box_hi[2];    ///< gain cells of the simulated box
  Box box;                     ///< the simulated box, m
};

/// Whether `box` is simulated in tiles: tile_size > 0 and an x or y extent beyond
/// tile_size + 2 * tile_overlap.
bool isTiled(const SimulationParams& params, const Box& box);

/// The tiles of `box`, x fastest: as many per axis as cores of at most tile_size take, the
/// axis's gain cells shared out evenly. Empty when the box is not tiled.
std::vector<TileBox> tileLayout(const SimulationParams& params, const Box& box);

/// A tile's own parameters: particle_count scaled to its area (per tile_size^2), a seed of
/// its own (tile `index`), tiling off, and `threads` CPU threads.
SimulationParams tileParams(const SimulationParams& params, const TileBox& tile, std::uint32_t index,
                            std::uint32_t threads);

}  // namespace nbv::detail
