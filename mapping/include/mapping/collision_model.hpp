#pragma once
#include <Eigen/Core>
#include <memory>

#include "mapping/occupancy_map.hpp"

namespace mapping {

/// The vehicle's collision volume. Box and cylinder are axis-aligned in the world frame (the
/// planner's state is a position; choose the cylinder for a yaw-independent footprint).
struct VehicleShape {
  enum class Kind { Sphere, Box, Cylinder } kind = Kind::Sphere;
  /// Sphere: x = radius. Box: half extents x, y, z. Cylinder: x = radius, z = half height
  /// (vertical axis). Metres, > 0.
  Eigen::Vector3d size = {0.5, 0.5, 0.3};
  /// Added to every half extent / radius before checking, m (>= 0).
  double safety_margin = 0.3;

  /// Throws std::invalid_argument naming the field if a size or the margin is bad.
  void validate() const;
  /// Half extents of the inflated shape's axis-aligned bounding box, m.
  Eigen::Vector3d inflatedHalfExtents() const;
  /// Radius of the smallest sphere around the shape (without the margin), m.
  double boundingRadius() const;
};

/// What to assume about space the map has never observed.
enum class UnknownPolicy {
  Pessimistic,  ///< unknown is an obstacle (the default for flight)
  Optimistic,   ///< unknown is free
};

/// Collision checks of the vehicle against the occupancy map.
///
/// Occupied space is checked with FCL `collide` of the inflated vehicle shape against an
/// `fcl::OcTree` that wraps the map's own OcTree (no copy: it is always in step with the
/// map). A straight sphere motion is one FCL collide of its swept capsule; box and cylinder
/// motions are sampled. Unknown space (OcTree leaves that do not exist) is found by an exact
/// walk of the octree against the shape's swept volume, which skips subtrees memoised as
/// fully known. FCL's Box–OcTree *distance* is wrong in
/// FCL 0.7, so nothing here uses distance queries.
///
/// Const methods are thread-safe while the map is not being modified.
class CollisionModel {
 public:
  /// Keeps a reference to `map`, which must outlive the model.
  CollisionModel(const OccupancyMap& map, VehicleShape shape,
                 UnknownPolicy unknown = UnknownPolicy::Pessimistic);
  ~CollisionModel();
  CollisionModel(CollisionModel&&) noexcept;
  CollisionModel& operator=(CollisionModel&&) noexcept;

  /// Call after the map changed, before the next check. Cheap (no copy of the tree): re-reads
  /// the map's tree and thresholds, forgets the memo of fully known subtrees, and rebuilds the
  /// FCL wrapper only if the map replaced its tree.
  void sync();

  /// True if the vehicle centred at `p` touches nothing occupied (nor unknown, if pessimistic).
  bool isFree(const Eigen::Vector3d& p) const;
  /// True if the vehicle can move in a straight line from `a` to `b`. `step` (m, > 0) is the
  /// sampling interval where the motion is sampled (box and cylinder shapes).
  bool isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double step) const;

  /// Unknown space inside this ball counts as free (the space the vehicle stands in before
  /// anything was scanned around it). Occupied cells still collide. radius <= 0 removes it.
  void setFreeBubble(const Eigen::Vector3d& centre, double radius);

  /// A model of the same map, unknown-space policy and free bubble for another shape (e.g. the
  /// body without its margin).
  CollisionModel withShape(const VehicleShape& shape) const;

  const VehicleShape& shape() const;
  UnknownPolicy unknownPolicy() const;
  const OccupancyMap& map() const;
  double resolution() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mapping
