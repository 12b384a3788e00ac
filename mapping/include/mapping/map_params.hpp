#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <limits>

namespace mapping {

/// Frontier extraction (frontiers.hpp). A frontier cell is a known-free leaf cell with at
/// least one unknown face neighbour; clusters are its 26-connected components.
struct FrontierParams {
  /// Clusters with fewer cells are dropped (single cells at scan edges are noise), cells.
  std::size_t min_cluster_size = 4;
  /// Cells of the dense grid the extraction may allocate (box clipped to the known map);
  /// a larger box is rejected with std::invalid_argument instead of exhausting memory.
  std::size_t max_grid_cells = std::size_t(1) << 28;
  /// Threads that spread frontier cells (FrontierTracker::spreadCells); 0: all hardware
  /// threads. A thread takes 32768 cells at least.
  int threads = 0;
};

/// Every parameter of the mapping module, with its default and unit. Plain numbers, so the
/// mission YAML can load it. validate() names the first bad field.
struct MapParams {
  /// OctoMap leaf edge, m. The key range is then +-32768 * resolution around the origin.
  double resolution = 0.25;
  /// Beams longer than this clear free space up to it and mark nothing occupied
  /// (OctoMap's maxrange), m; <= 0: unlimited.
  double max_range = 60.0;
  /// Beams clear free space only this far from the sensor, m; a hit beyond still marks its
  /// cell occupied. A heading error of e rad moves a beam's cells by e * range: this bounds
  /// how far off the space is that the vehicle may fly in (pessimistic policy). <= 0: as far
  /// as the beam goes (OctoMap).
  double free_range = 0.0;
  /// No-return beams (Scan::misses) clear free space up to this distance and never mark
  /// anything occupied, m; 0: misses are ignored.
  double no_return_clear_range = 20.0;
  /// Sensor model: probability a hit / a traversed cell is occupied (OctoMap defaults).
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  /// Occupancy probability clamping (OctoMap defaults): keeps the map updatable.
  double clamp_min = 0.1192;
  double clamp_max = 0.971;
  /// A leaf is occupied at or above this probability, free below it (OctoMap's rule).
  double occupancy_threshold = 0.5;
  /// A cell that returned beams in this many scans (insertions) is pinned at clamp_max: no
  /// beam clears it again, and one reaching clamp_max by its log-odds is pinned too. A thin
  /// structure (a scaffold pole, a wire) fills a fraction of its cell; the beams passing beside
  /// it through the cell would erase it from the map, and the vehicle would fly into it. Over
  /// a flight past a scaffold (docs/history.md) 1 left no pole cell free, 2 left some. The
  /// worlds are static; with a noisy sensor a stray hit is pinned as well (a margin of
  /// caution). 0 = OctoMap's rule: every cell stays updatable.
  int pin_after_hit_scans = 1;
  /// Updates are confined to this axis-aligned box (cells outside are never touched), m.
  Eigen::Vector3d box_min = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d box_max = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  /// Threads for ray casting and de-duplication; 0: all hardware threads. 1 by default: on
  /// the shared 2-core dev machine two threads were slower than one (docs/history.md).
  int threads = 1;
  /// Scans with fewer beams are ray-cast on the calling thread (threads do not pay), beams.
  std::size_t min_beams_per_thread = 256;
  /// Leaf changes kept for OccupancyMap::changesSince (oldest dropped first), entries.
  std::size_t change_log_capacity = std::size_t(1) << 20;
  /// De-duplication voxel of the fused dense cloud, m.
  double fused_voxel = 0.05;
  /// De-duplication voxel of the collider cloud handed to nbv (minimum point spacing), m.
  double collider_voxel = 0.1;
  FrontierParams frontier;

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

}  // namespace mapping
