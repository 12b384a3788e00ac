#pragma once
// OcTreeKey.h uses these without including them.
#include <cstddef>
#include <cstdint>
#include <vector>
#include <octomap/OcTreeKey.h>

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "mapping/map_params.hpp"

namespace octomap {
class OcTree;
}

namespace mapping {

/// What the map knows of a point in space.
enum class Occupancy : std::uint8_t { Unknown, Free, Occupied };

/// One scan. Each hit marks its cell occupied and clears the cells on the way from its origin;
/// each miss (a no-return beam's end point) only clears, up to MapParams::no_return_clear_range.
/// Beams share `origin` unless per-beam origins are given (a moving push-broom scanner):
/// `hit_origins` / `miss_origins` are then empty or exactly as long as `hits` / `misses`.
struct Scan {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> hits;
  std::vector<Eigen::Vector3d> misses;
  std::vector<Eigen::Vector3d> hit_origins;
  std::vector<Eigen::Vector3d> miss_origins;
};

/// A leaf cell whose occupancy class changed (unknown -> known, free <-> occupied).
struct LeafChange {
  octomap::OcTreeKey key;
  Occupancy before;
  Occupancy after;
};

/// What one insertion did.
struct InsertStats {
  std::size_t beams = 0;             ///< beams ray-cast
  std::size_t dropped_non_finite = 0;
  std::size_t free_cells = 0;        ///< distinct cells updated as free
  std::size_t occupied_cells = 0;    ///< distinct cells updated as occupied
  std::size_t changed_leaves = 0;    ///< leaves whose class changed
};

/// The vehicle's occupancy map: an OctoMap OcTree fused from scans.
///
/// Insertion is OctoMap's insertPointCloud made batched: beams are ray-cast in parallel with
/// OctoMap's own DDA (computeRayKeys), the cells are de-duplicated in a flat hash set, sorted
/// in Morton (tree) order and applied in one depth-first pass that visits each touched inner
/// node once. Per scan every cell gets at most one update and occupied wins over free, as in
/// OctoMap. With pin_after_hit_scans = 0 the resulting tree is equal to insertPointCloud's (same origin, same maxrange)
/// leaf by leaf, log-odds bit for bit (tests/mapping/test_occupancy_map.cpp); with a box or
/// per-beam origins it is defined by the same rule (OctoMap's own BBX mode instead drops
/// beams that end outside the box).
class OccupancyMap {
 public:
  /// Per cell (by Morton code) not yet pinned, the scans it returned beams in.
  using HitScans = std::unordered_map<std::uint64_t, std::uint8_t>;

  explicit OccupancyMap(const MapParams& params = {});
  /// Default parameters with this leaf edge, m (> 0).
  explicit OccupancyMap(double resolution);
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;

  /// Fuses a scan. Non-finite points are dropped and counted (logged); a beam end or origin
  /// beyond the key range throws std::invalid_argument naming it; mismatched per-beam origin
  /// counts throw std::invalid_argument.
  InsertStats insertScan(const Scan& scan);
  /// Marks each point's cell occupied once, clearing nothing: for clouds without sensor
  /// origins (files). Logged as such.
  InsertStats insertOccupiedOnly(const std::vector<Eigen::Vector3d>& points);
  InsertStats insertOccupiedOnly(const std::vector<Eigen::Vector3f>& points);

  Occupancy occupancy(const Eigen::Vector3d& p) const;
  bool isKnown(const Eigen::Vector3d& p) const { return occupancy(p) != Occupancy::Unknown; }
  double resolution() const;
  const MapParams& params() const { return params_; }
  const octomap::OcTree& tree() const;
  /// The tree, shared (e.g. with an fcl::OcTree). It is modified by the insert calls.
  std::shared_ptr<const octomap::OcTree> sharedTree() const;
  /// Centre of a leaf key's cell, m.
  Eigen::Vector3d keyToCoord(const octomap::OcTreeKey& key) const;
  /// Whether p lies within the key range (+-32768 * resolution).
  bool inKeyRange(const Eigen::Vector3d& p) const;

  /// Increases by one on every insertion that changed any leaf value; starts at 0.
  std::uint64_t revision() const { return revision_; }
  /// Appends to `out` the class changes made after revision `since` (oldest first; one leaf
  /// may appear more than once). Returns false when the bounded log no longer reaches back
  /// that far: the caller must then resynchronise from tree().
  bool changesSince(std::uint64_t since, std::vector<LeafChange>& out) const;
  /// Called after every insertion that changed a leaf's class, with the new revision.
  using ChangeListener = std::function<void(std::uint64_t revision, const std::vector<LeafChange>&)>;
  void setChangeListener(ChangeListener listener) { listener_ = std::move(listener); }

  /// Writes the map, by extension: .bt (OctoMap binary: max-likelihood) or .ot (full
  /// probabilities), atomically (temp file + rename). std::runtime_error naming the path.
  void save(const std::string& path) const;
  /// Reads a .bt or .ot map; resolution from the file, the rest from `params`.
  /// std::runtime_error naming the file when it is missing, truncated or not an OcTree.
  static OccupancyMap load(const std::string& path, const MapParams& params = {});
  /// A map from any file: .bt/.ot through load(), a cloud (cloud_io.hpp: .pcd, .ply, .xyz,
  /// .csv, .las) inserted occupied-only, since a file has no sensor origins (logged). A cloud
  /// reaching beyond the key range, or any loading problem: std::runtime_error naming the file.
  static OccupancyMap fromFile(const std::string& path, const MapParams& params = {});

 private:
  class Tree;
  struct Scratch;
  InsertStats apply(InsertStats stats);
  /// insertOccupiedOnly for either point type, the cells found on every core.
  template <class P>
  InsertStats insertOccupied(const std::vector<P>& points);

  MapParams params_;
  std::shared_ptr<Tree> tree_;
  std::uint64_t revision_ = 0;
  struct LoggedChange {
    std::uint64_t revision;
    LeafChange change;
  };
  std::deque<LoggedChange> log_;
  std::uint64_t log_floor_ = 0;  ///< changes after this revision are all in log_
  ChangeListener listener_;
  std::unique_ptr<Scratch> scratch_;  ///< buffers reused from scan to scan
  HitScans hit_scans_;  ///< MapParams::pin_after_hit_scans
};

}  // namespace mapping
