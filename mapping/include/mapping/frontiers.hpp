#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "mapping/map_params.hpp"
#include "mapping/occupancy_map.hpp"

namespace mapping {

/// A connected group of frontier cells: known-free leaf cells with an unknown face neighbour.
struct FrontierCluster {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< mean of the cell centres, m
  std::vector<Eigen::Vector3d> cells;                  ///< cell centres, m
  Eigen::AlignedBox3d bounds;                          ///< of the cell centres, m
  std::size_t size() const { return cells.size(); }
};

/// The frontier clusters of `map` with cell centres inside `box` (26-connected, at least
/// params.min_cluster_size cells), largest first. The box is clipped to the known part of the
/// map, which is rasterised once into a dense grid: linear in the box's cell count (a
/// 64 x 64 x 32 m box at 0.25 m in tens of milliseconds, docs/benchmarks.md). Neighbours just
/// outside the box count, so a frontier on the box face is found. A grid above
/// params.max_grid_cells throws std::invalid_argument.
std::vector<FrontierCluster> findFrontiers(const OccupancyMap& map, const Eigen::AlignedBox3d& box,
                                           const FrontierParams& params = {});

}  // namespace mapping
