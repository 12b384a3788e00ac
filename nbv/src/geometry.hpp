#pragma once
// The grids derived from the parameters and the box: G_SHT (the spatial hash shared by
// particles and colliders), G_IG (the information-gain grid) and the step's constants.
#include <cstdint>
#include <vector>

#include "nbv/params.hpp"
#include "physics.hpp"

namespace nbv::detail {

struct Geometry {
  HashGrid hash;      ///< G_SHT, shared by particles and colliders
  GridGeometry gain;  ///< G_IG
  StepConstants step;
};

Geometry makeGeometry(const SimulationParams& params, const Box& box);

/// Origin of binary16 collider positions: the centre of b.
inline Float3 halfOrigin(const Box& b) {
  const Eigen::Vector3f c = 0.5f * (b.min + b.max);
  return Float3{c.x(), c.y(), c.z()};
}

/// The spatial hash of a point set: `keys` sorted as (cell key << 32 | index) (ties broken by
/// index, so deterministic), CellStart/CellStop filled for the occupied keys, which are listed
/// in `occupied` (the next call resets only those, not the whole table). Keys of points
/// outside the grid are kOutside and sort last, with no range.
void sortByCell(const HashGrid& grid, const Float4* points, std::uint32_t n, std::uint32_t threads,
                std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& start,
                std::vector<std::uint32_t>& stop, std::vector<std::uint32_t>& occupied);

/// The most a particle moves in one step, m (max_displacement_fraction of its radius).
float maxDisplacement(const SimulationParams& params);

/// G_SHT's cell edge: hash_cell_size, or the contact distance where that is 0.
float hashCellSize(const SimulationParams& params);

}  // namespace nbv::detail
