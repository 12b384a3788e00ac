#pragma once
// The host side of the collider cloud: the colliders kept after downsampling, with clearance
// queries through the spatial hash, and the free-fall spans of the hash columns above them.
#include <cstdint>
#include <cmath>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>

#include "nbv/params.hpp"
#include "physics.hpp"
#include "grid.hpp"

namespace nbv::detail {

/// The colliders kept after downsampling, with a sparse host hash over G_SHT's cells.
///
/// A point is kept when it lies in the grid and no kept collider is closer than d (so every
/// point offered lies within d of a collider: no gap a particle could tunnel through). A batch
/// is thinned in its order; one of kSlabbedBatch points or more (a recorded cloud at survey
/// scale: 5·10^7) in slabs across x of at least d (kSlabWidth), on every core: the even
/// slabs at once (they lie d apart), then the odd ones against them. The slabs depend on the
/// grid alone, so the colliders kept are the same at any thread count.
class ColliderSet {
 public:
  static constexpr std::size_t kSlabbedBatch = std::size_t(1) << 20;
  static constexpr float kSlabWidth = 8.f;  ///< m, or d where d is wider

  ColliderSet(const HashGrid& grid, float min_distance, std::uint32_t threads = 0)
      : grid_(grid), min_distance_(min_distance), threads_(threads), kept_(grid, min_distance) {}
  /// Keeps each point that lies in the grid and has no kept collider closer than d;
  /// returns the newly kept points (what a backend uploads).
  std::vector<Float4> add(const std::vector<Eigen::Vector3f>& points);
  /// True when no collider lies within `radius` of p.
  bool isFree(const Float3& p, float radius) const { return !kept_.anyWithin(p, radius); }
  std::size_t size() const { return kept_.points.size(); }
  const std::vector<Float4>& points() const { return kept_.points; }

  /// Kept colliders with their hash: the set's own, or one slab's while a batch is thinned.
  struct Store {
    Store(const HashGrid& grid, float min_distance)
        : grid(grid), voxel(0.999f * min_distance / std::sqrt(3.f)) {}
    bool anyWithin(const Float3& p, float radius) const;
    /// A point whose voxel holds a collider of this store lies closer than d to it.
    bool voxelTaken(const Float3& p) const { return taken.count(voxelOf(p)) > 0; }
    void insert(const Float3& p);
    std::uint64_t voxelOf(const Float3& p) const;
    HashGrid grid;
    /// Voxels of edge just under d/sqrt(3) that hold a kept collider: two points in one lie
    /// closer than d, so a point whose voxel is taken is refused without the neighbour search
    /// (the same answer; at survey scale it is most points: 51 M offered, 1.8 M kept).
    float voxel;
    std::unordered_set<std::uint64_t> taken;
    std::vector<Float4> points;
    std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> cells;  // linear cell -> points
  };

 private:
  std::vector<Float4> addInSlabs(const std::vector<Eigen::Vector3f>& points);
  /// The grid cell of q, or kOutside (also for a non-finite q).
  std::uint32_t cellOf(const Eigen::Vector3f& q) const;
  HashGrid grid_;
  float min_distance_;
  std::uint32_t threads_;
  Store kept_;
};

/// The highest and the lowest collider in each hash column (x fastest), kept up to date point
/// by point: a round adds its new colliders, not the whole cloud again.
struct ColumnExtremes {
  explicit ColumnExtremes(const HashGrid& grid);  ///< no collider yet
  void add(const HashGrid& grid, const std::vector<Float4>& colliders);
  std::vector<float> high, low;  ///< -inf / +inf in a column without colliders
};

/// The free-fall span of every hash column (x fastest) for colliders of these extremes: the
/// highest collider within free_fall_reach plus free_fall_clearance (at most b's top) and the
/// lowest minus it; bottom = +inf where no collider is near.
std::vector<ColumnSpan> columnSpans(const HashGrid& grid, const ColumnExtremes& extremes,
                                    const SimulationParams& params, const Box& box);

}  // namespace nbv::detail
