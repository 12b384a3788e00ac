#pragma once
// FUEL's frontier information structure (Zhou et al., RA-L 2021, Sec. IV; their code's
// FrontierFinder::searchFrontiers): frontier clusters kept from map update to map update.
// Only the clusters in the region the map changed in are looked at again; one that lost a
// cell is removed and its region re-clustered, the others keep their identity (and whatever
// a planner keeps per cluster: viewpoints, the costs between them).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "mapping/frontiers.hpp"
#include "mapping/occupancy_map.hpp"

namespace mapping {

/// How clusters are grown and split (FUEL's frontier/* parameters, in metres).
struct FrontierStructureParams {
  /// Clusters of this many cells or fewer are dropped (FUEL: cluster_min), cells.
  std::size_t min_cluster_cells = 100;
  /// A cluster with a (down-sampled) cell farther than this from its centroid in x-y is split
  /// in two along its principal axis, recursively (FUEL: cluster_size_xy), m.
  double max_cluster_radius_xy_m = 2.0;
  /// Voxel of the down-sampled cells (FUEL: down_sample 3 x its 0.1 m map), m.
  double downsample_voxel_m = 0.3;
  /// Frontier cells lower than this above the box's floor are ground noise and left out
  /// (FUEL: 0.4 m, in expandFrontier), m.
  double min_height_m = 0.4;
  /// New clusters are grown from the frontier cells of the changed region grown by this
  /// margin (FUEL: 1, 1, 0.5 m), m.
  Eigen::Vector3d search_margin_m = Eigen::Vector3d(1.0, 1.0, 0.5);
};

/// A frontier cluster with its identity: cells, down-sampled cells, centroid and bounds.
struct TrackedFrontier {
  std::uint64_t id = 0;                          ///< unique over the structure's life
  std::vector<Eigen::Vector3d> cells;            ///< cell centres, m
  std::vector<Eigen::Vector3d> filtered;         ///< the cells down-sampled (voxel centroids), m
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< mean of the cells, m
  Eigen::AlignedBox3d bounds;                    ///< of the cell centres, m
};

/// A cluster of `cells` (not empty), its down-sampled cells on a voxel of `voxel_m`.
TrackedFrontier makeFrontier(std::vector<Eigen::Vector3d> cells, double voxel_m);

/// FUEL's splitHorizontally: while a piece has a down-sampled cell farther than
/// max_radius_xy_m from its centroid in x-y, it is cut in two by the line through its
/// centroid across the first principal axis of its down-sampled cells' x-y spread. The
/// pieces, none over the limit (a piece that will not split, all its cells on one side, is
/// kept whole). Ids are left 0.
std::vector<TrackedFrontier> splitAlongPrincipalAxis(TrackedFrontier cluster, double max_radius_xy_m, double voxel_m);

/// The box of the cells whose class changed after map revision `since` (empty when none), or
/// nothing when the map's bounded log no longer reaches back that far.
std::optional<Eigen::AlignedBox3d> changedRegion(const OccupancyMap& map, std::uint64_t since);

class FrontierStructure {
 public:
  explicit FrontierStructure(FrontierStructureParams params = {});

  /// What an update did, by cluster id.
  struct Changes {
    std::vector<std::uint64_t> removed, added;
    bool rebuilt = false;  ///< every cluster was dropped and the whole box searched anew
  };

  /// Brings the clusters up to date with `map`, through `tracker` (updated first): clusters
  /// whose bounds meet the region changed since the last update and that hold a cell no
  /// longer frontier are removed; the frontier cells near that region (and those the removed
  /// clusters kept) that belong to no cluster are grown into new 26-connected clusters, split
  /// where too large. The first call, and one after the map's log lost track, searches the
  /// whole box. `tracker` must be the one of this structure's every call.
  Changes update(const OccupancyMap& map, FrontierTracker& tracker);

  /// The clusters, oldest first.
  const std::vector<TrackedFrontier>& clusters() const { return clusters_; }
  /// The cluster of this id, or null.
  const TrackedFrontier* find(std::uint64_t id) const;
  /// The map revision the clusters show.
  std::uint64_t revision() const { return revision_; }
  const FrontierStructureParams& params() const { return params_; }

 private:
  /// Grows the unowned frontier cells reachable from `seeds` into clusters (split, with ids).
  std::vector<std::uint64_t> grow(const std::vector<Eigen::Vector3d>& seeds, const OccupancyMap& map,
                                  const FrontierTracker& tracker);

  /// The flag of the cell around p: its index into flags_, or kOutside.
  std::size_t flagIndex(const Eigen::Vector3d& p) const;

  enum Flag : std::uint8_t { kOwned = 1, kTaken = 2 };  ///< in a cluster; grown in this call
  static constexpr std::size_t kOutside = ~std::size_t(0);

  FrontierStructureParams params_;
  std::vector<TrackedFrontier> clusters_;
  /// Per cell of the tracker's box (a dense grid at the map's resolution), its Flags.
  std::vector<std::uint8_t> flags_;
  Eigen::Vector3d flags_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i flags_dims_ = Eigen::Vector3i::Zero();
  double flags_step_ = 1.0;
  std::uint64_t next_id_ = 1;
  std::uint64_t revision_ = 0;
  bool started_ = false;
};

}  // namespace mapping
