#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sim_world/world.hpp"

namespace sim_world {

/// Where a vehicle could look from and what it could see: the ceiling of surface coverage that
/// any planner can reach in a world with a given sensor and vehicle.
struct ObservabilityParams {
  double voxel_size_m = 0.5;   ///< reachable space is a grid of cubes of this edge, m (> 0, < 2 clearance_m)
  double clearance_m = 0.8;    ///< a cube's centre needs this much room: vehicle radius + safety margin, m (> 0)
  double max_range_m = 30.0;   ///< sensor range, m (> 0)
  /// Highest elevation the sensor looks at, deg in [-90, 90]. The downward Hokuyo fan of 270 deg,
  /// turned by the vehicle's yaw, looks from straight down to 45 deg above the horizontal.
  double max_elevation_deg = 45.0;
  int rays_per_sample = 256;   ///< tries from each sample to find reachable space (> 0)
  unsigned threads = 2;        ///< for the ray casts
  unsigned seed = 1;           ///< draws the ray directions
};

/// Indices of the `samples` (surface points, as Coverage draws them) that a sensor of the
/// params' range and field of view sees from some point of the free space reachable from
/// `start`. Reachable space: cubes whose centre has the clearance, joined face to face to the
/// cube holding `start`. A sample counts as seen when a ray from it, within the directions
/// the sensor can look back along and within range, enters a reachable cube before it meets
/// a surface. Rays are drawn at random, so a sample seen only through a very small opening
/// may be missed: the share is a slight underestimate of the true ceiling, converging as
/// rays_per_sample grows. Throws std::invalid_argument for bad params or a `start` outside
/// the box or without the clearance.
std::vector<std::uint32_t> observableSamples(const World& world, const std::vector<Eigen::Vector3d>& samples,
                                             const Eigen::Vector3d& start, const ObservabilityParams& params = {});

}  // namespace sim_world
