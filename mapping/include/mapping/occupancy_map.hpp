#pragma once
#include <Eigen/Core>
#include <memory>
#include <vector>

namespace octomap {
class OcTree;
}

namespace mapping {

/// What the map knows of a point in space.
enum class Occupancy { Unknown, Free, Occupied };

/// One scan: the sensor origin and the beam end points that hit something.
struct Scan {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> hits;
};

/// The vehicle's occupancy map: an OctoMap OcTree fused from scans.
class OccupancyMap {
 public:
  /// @param resolution leaf edge length, m (> 0)
  explicit OccupancyMap(double resolution);
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;

  /// Fuses a scan: free space along each beam, occupied at each hit.
  void insertScan(const Scan& scan);

  Occupancy occupancy(const Eigen::Vector3d& p) const;
  double resolution() const;
  const octomap::OcTree& tree() const;

 private:
  std::unique_ptr<octomap::OcTree> tree_;
};

}  // namespace mapping
