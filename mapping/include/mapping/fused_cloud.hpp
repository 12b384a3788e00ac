#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <vector>

#include "mapping/map_params.hpp"

namespace mapping {

/// The fused dense cloud of every scan's hits, de-duplicated on a fine voxel grid
/// (MapParams::fused_voxel: the first point of each voxel is kept), and the coarser collider
/// cloud for nbv (MapParams::collider_voxel), handed over incrementally.
class FusedCloud {
 public:
  explicit FusedCloud(const MapParams& params = {});
  ~FusedCloud();
  FusedCloud(FusedCloud&&) noexcept;
  FusedCloud& operator=(FusedCloud&&) noexcept;

  /// Adds the points that fall in voxels not yet occupied; returns how many entered the
  /// dense cloud. Non-finite points are dropped and counted (logged); a point beyond the
  /// voxel grid's range (+-2^20 voxels) throws std::invalid_argument naming it.
  std::size_t insert(const std::vector<Eigen::Vector3d>& points);
  std::size_t insert(const std::vector<Eigen::Vector3f>& points);

  /// The dense cloud, m.
  const std::vector<Eigen::Vector3f>& points() const { return dense_; }
  std::size_t size() const { return dense_.size(); }
  /// The whole collider cloud (one point per collider voxel), m.
  const std::vector<Eigen::Vector3f>& colliderPoints() const { return collider_; }
  /// The collider points added since the previous call (all of them on the first): the
  /// NBV round's increment, without re-copying the cloud.
  std::vector<Eigen::Vector3f> takeNewColliderPoints();
  /// Collider points not yet taken.
  std::size_t pendingColliderPoints() const { return collider_.size() - taken_; }
  std::size_t droppedNonFinite() const { return dropped_non_finite_; }

 private:
  struct Grids;
  template <class P>
  std::size_t insertPoints(const std::vector<P>& points);

  MapParams params_;
  std::unique_ptr<Grids> grids_;
  std::vector<Eigen::Vector3f> dense_, collider_;
  std::size_t taken_ = 0;
  std::size_t dropped_non_finite_ = 0;
};

/// The collider cloud of a whole recorded cloud at once (`nbv plan`): what a FusedCloud's
/// colliderPoints() holds after insert(points) — the first point of each
/// MapParams::collider_voxel voxel, in the points' order — without the dense cloud, which a
/// plan does not use (at survey scale it held nearly every point, and its voxel set 2 GB).
/// Contiguous chunks are de-duplicated on `threads` workers (0: all), then merged in order.
/// Non-finite points are dropped; one beyond the grid's range throws std::invalid_argument.
std::vector<Eigen::Vector3f> colliderCloud(const std::vector<Eigen::Vector3f>& points, const MapParams& params,
                                           int threads = 0);

}  // namespace mapping
