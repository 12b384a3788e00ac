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

namespace nbv::detail {

/// The colliders kept after downsampling, with a sparse host hash over G_SHT's cells.
class ColliderSet {
 public:
  ColliderSet(const HashGrid& grid, float min_distance)
      : grid_(grid), min_distance_(min_distance), voxel_(0.999f * min_distance / std::sqrt(3.f)) {}
  /// Keeps each point that lies in the grid and has no kept collider closer than d;
  /// returns the newly kept points (what a backend uploads).
  std::vector<Float4> add(const std::vector<Eigen::Vector3f>& points);
  /// True when no collider lies within `radius` of p.
  bool isFree(const Float3& p, float radius) const;
  std::size_t size() const { return points_.size(); }
  const std::vector<Float4>& points() const { return points_; }

 private:
  bool anyWithin(const Float3& p, float radius) const;
  std::uint64_t voxelOf(const Float3& p) const;
  HashGrid grid_;
  float min_distance_;
  /// Voxels of edge just under d/sqrt(3) that hold a kept collider: two points in one lie
  /// closer than d, so a point whose voxel is taken is refused without the neighbour search
  /// (the same answer; at survey scale it is most points: 51 M offered, 1.8 M kept).
  float voxel_;
  std::unordered_set<std::uint64_t> taken_;
  std::vector<Float4> points_;
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> cells_;  // linear cell -> points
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
