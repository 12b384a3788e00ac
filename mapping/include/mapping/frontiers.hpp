#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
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
/// 64 x 64 x 32 m box at 0.25 m in tens of milliseconds, docs/history.md). Neighbours just
/// outside the box count, so a frontier on the box face is found. A grid above
/// params.max_grid_cells throws std::invalid_argument.
std::vector<FrontierCluster> findFrontiers(const OccupancyMap& map, const Eigen::AlignedBox3d& box,
                                           const FrontierParams& params = {});

/// findFrontiers kept up to date from call to call, for a map that grows scan by scan: the
/// dense grid of the box and its frontier flags are updated only where the map's change log
/// says a leaf changed its class, so a call costs the changes and the frontier cells it
/// clusters, not the box's cell count. It starts from the empty map (every map's revision 0);
/// a map loaded from a file, or one whose bounded log no longer reaches back to the last call
/// (OccupancyMap::changesSince), makes it rasterise the whole box. The clusters equal
/// findFrontiers(map, box, params) (tests/mapping/test_frontiers.cpp).
class FrontierTracker {
 public:
  /// Throws std::invalid_argument when the box is empty, leaves the map's key range, or spans
  /// more than params.max_grid_cells cells.
  FrontierTracker(const OccupancyMap& map, const Eigen::AlignedBox3d& box, FrontierParams params = {});
  ~FrontierTracker();
  FrontierTracker(FrontierTracker&&) noexcept;
  FrontierTracker& operator=(FrontierTracker&&) noexcept;

  /// Takes in the map's changes since the last call without clustering: called as the map
  /// grows, it keeps the changes to take in few and within the log's reach, so that a later
  /// clusters() does not rasterise the whole box.
  void update(const OccupancyMap& map);
  /// The frontier clusters of `map` now (the map given to the constructor, or one with the
  /// same resolution), largest first.
  std::vector<FrontierCluster> clusters(const OccupancyMap& map);
  /// A ball of space whose frontier cells spreadCells passes over.
  struct Ball {
    Eigen::Vector3d centre;
    double radius;  ///< m
    bool contains(const Eigen::Vector3d& p) const { return (p - centre).squaredNorm() < radius * radius; }
  };
  /// Frontier cells spread over the map, one per cube of `spacing_m` (cubes aligned to the
  /// map's origin): of the cube's cells that belong to a cluster of at least
  /// params.min_cluster_size cells and lie in none of the balls `kept_out`, the one nearest
  /// the cube's centre (equal distances: the first in grid order, z then y then x). The cubes
  /// come in grid order. The cells clusters() would give for the same choice, for one pass
  /// over the frontier cells instead of their clustering. A cube's other cells are looked at
  /// only where its nearest is kept out or in a smaller cluster, so balls cost little.
  /// Throws std::invalid_argument unless spacing_m > 0.
  std::vector<Eigen::Vector3d> spreadCells(const OccupancyMap& map, double spacing_m,
                                           const std::vector<Ball>& kept_out = {});

  // The box's dense grid as of the last update() or clusters(): lookups that cost no tree
  // search, for a strategy that asks many (FUEL's viewpoints, frontier_structure.hpp).

  /// The class of the cell around `p`; Unknown outside the box and its one-cell rim.
  Occupancy occupancy(const Eigen::Vector3d& p) const;
  /// Whether the cell around `p` is a frontier cell (false outside the box).
  bool isFrontier(const Eigen::Vector3d& p) const;
  /// The centres of the frontier cells that lie in `within`, in grid order.
  std::vector<Eigen::Vector3d> frontierCells(const OccupancyMap& map, const Eigen::AlignedBox3d& within) const;
  /// True when every cell the segment from `from` to `to` passes, the cell of `from` excepted,
  /// is known free: a sensor at `to` would see the cell of `from` (exact voxel traversal).
  bool clearLine(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const;
  /// The box of the grid's inner cells (the box given to the constructor, out to whole cells), m.
  Eigen::AlignedBox3d bounds() const;

 private:
  class Grid;
  std::unique_ptr<Grid> grid_;
};

}  // namespace mapping
