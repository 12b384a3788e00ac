#include "mapping/occupancy_map.hpp"

#include <octomap/OcTree.h>

#include <stdexcept>
#include <string>

namespace mapping {

OccupancyMap::OccupancyMap(double resolution) {
  if (!(resolution > 0.0)) {
    throw std::invalid_argument("map resolution must be > 0 m, got " + std::to_string(resolution));
  }
  tree_ = std::make_unique<octomap::OcTree>(resolution);
}

OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

void OccupancyMap::insertScan(const Scan& scan) {
  octomap::Pointcloud cloud;
  cloud.reserve(scan.hits.size());
  for (const auto& h : scan.hits) cloud.push_back(float(h.x()), float(h.y()), float(h.z()));
  const octomap::point3d origin(float(scan.origin.x()), float(scan.origin.y()),
                                float(scan.origin.z()));
  tree_->insertPointCloud(cloud, origin);
}

Occupancy OccupancyMap::occupancy(const Eigen::Vector3d& p) const {
  const octomap::OcTreeNode* node = tree_->search(p.x(), p.y(), p.z());
  if (node == nullptr) return Occupancy::Unknown;
  return tree_->isNodeOccupied(node) ? Occupancy::Occupied : Occupancy::Free;
}

double OccupancyMap::resolution() const { return tree_->getResolution(); }
const octomap::OcTree& OccupancyMap::tree() const { return *tree_; }

}  // namespace mapping
