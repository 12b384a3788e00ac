#include "mapping/frontier_structure.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace mapping {

namespace {

/// FUEL's haveOverlap: the boxes meet, within a millimetre.
bool overlap(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  for (int k = 0; k < 3; ++k)
    if (std::max(a.min()[k], b.min()[k]) > std::min(a.max()[k], b.max()[k]) + 1e-3) return false;
  return true;
}

}  // namespace

TrackedFrontier makeFrontier(std::vector<Eigen::Vector3d> cells, double voxel_m) {
  TrackedFrontier f;
  f.cells = std::move(cells);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Eigen::Vector3d& c : f.cells) {
    f.centroid += c;
    f.bounds.extend(c);
    cloud->points.emplace_back(float(c.x()), float(c.y()), float(c.z()));
  }
  f.centroid /= double(std::max<std::size_t>(1, f.cells.size()));
  cloud->width = std::uint32_t(cloud->points.size());
  cloud->height = 1;
  pcl::PointCloud<pcl::PointXYZ> filtered;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(float(voxel_m), float(voxel_m), float(voxel_m));
  grid.filter(filtered);
  for (const pcl::PointXYZ& p : filtered.points) f.filtered.emplace_back(p.x, p.y, p.z);
  return f;
}

std::vector<TrackedFrontier> splitAlongPrincipalAxis(TrackedFrontier cluster, double max_radius_xy_m, double voxel_m) {
  const Eigen::Vector2d mean = cluster.centroid.head<2>();
  const bool too_large = std::any_of(cluster.filtered.begin(), cluster.filtered.end(), [&](const Eigen::Vector3d& c) {
    return (c.head<2>() - mean).norm() > max_radius_xy_m;
  });
  if (!too_large) return {std::move(cluster)};
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector3d& c : cluster.filtered) cov += (c.head<2>() - mean) * (c.head<2>() - mean).transpose();
  // Eigenvalues come in increasing order: the last vector is the first principal axis.
  const Eigen::Vector2d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvectors().col(1);
  std::vector<Eigen::Vector3d> ahead, behind;
  for (const Eigen::Vector3d& c : cluster.cells) ((c.head<2>() - mean).dot(axis) >= 0 ? ahead : behind).push_back(c);
  if (ahead.empty() || behind.empty()) return {std::move(cluster)};
  std::vector<TrackedFrontier> pieces = splitAlongPrincipalAxis(makeFrontier(std::move(ahead), voxel_m), max_radius_xy_m, voxel_m);
  for (TrackedFrontier& p : splitAlongPrincipalAxis(makeFrontier(std::move(behind), voxel_m), max_radius_xy_m, voxel_m))
    pieces.push_back(std::move(p));
  return pieces;
}

std::optional<Eigen::AlignedBox3d> changedRegion(const OccupancyMap& map, std::uint64_t since) {
  std::vector<LeafChange> changes;
  if (map.revision() < since || !map.changesSince(since, changes)) return std::nullopt;
  Eigen::AlignedBox3d region;
  for (const LeafChange& c : changes) region.extend(map.keyToCoord(c.key));
  return region;
}

FrontierStructure::FrontierStructure(FrontierStructureParams params) : params_(std::move(params)) {}

const TrackedFrontier* FrontierStructure::find(std::uint64_t id) const {
  const auto it = std::find_if(clusters_.begin(), clusters_.end(), [&](const TrackedFrontier& c) { return c.id == id; });
  return it == clusters_.end() ? nullptr : &*it;
}

std::size_t FrontierStructure::flagIndex(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d g = (p - flags_origin_) / flags_step_;
  for (int k = 0; k < 3; ++k)
    if (!(g[k] >= 0.0) || g[k] >= double(flags_dims_[k])) return kOutside;
  return (std::size_t(g.z()) * std::size_t(flags_dims_.y()) + std::size_t(g.y())) * std::size_t(flags_dims_.x()) +
         std::size_t(g.x());
}

FrontierStructure::Changes FrontierStructure::update(const OccupancyMap& map, FrontierTracker& tracker) {
  tracker.update(map);
  const double res = map.resolution();
  Changes changes;
  const std::optional<Eigen::AlignedBox3d> region = started_ ? changedRegion(map, revision_) : std::nullopt;
  revision_ = map.revision();
  std::vector<Eigen::Vector3d> seeds;
  if (!region) {
    for (const TrackedFrontier& c : clusters_) changes.removed.push_back(c.id);
    clusters_.clear();
    const Eigen::AlignedBox3d bounds = tracker.bounds();
    flags_origin_ = bounds.min();
    flags_step_ = res;
    flags_dims_ = (bounds.sizes() / res).array().round().cast<int>().max(1).matrix();
    flags_.assign(std::size_t(flags_dims_.prod()), 0);
    changes.rebuilt = true;
    started_ = true;
    seeds = tracker.frontierCells(map, bounds);
  } else {
    if (region->isEmpty()) return changes;
    // A cluster in the changed region that lost a cell goes; the cells it keeps are grown anew.
    const Eigen::AlignedBox3d near(region->min().array() - res, region->max().array() + res);
    std::vector<TrackedFrontier> kept;
    for (TrackedFrontier& c : clusters_) {
      const auto lost = [&](const Eigen::Vector3d& p) { return !tracker.isFrontier(p); };
      if (!overlap(c.bounds, near) || std::none_of(c.cells.begin(), c.cells.end(), lost)) {
        kept.push_back(std::move(c));
        continue;
      }
      changes.removed.push_back(c.id);
      for (const Eigen::Vector3d& p : c.cells) {
        flags_[flagIndex(p)] &= std::uint8_t(~kOwned);
        if (!lost(p)) seeds.push_back(p);
      }
    }
    clusters_ = std::move(kept);
    const Eigen::AlignedBox3d search(region->min() - params_.search_margin_m, region->max() + params_.search_margin_m);
    const std::vector<Eigen::Vector3d> near_cells = tracker.frontierCells(map, search.intersection(tracker.bounds()));
    seeds.insert(seeds.end(), near_cells.begin(), near_cells.end());
  }
  changes.added = grow(seeds, map, tracker);
  return changes;
}

std::vector<std::uint64_t> FrontierStructure::grow(const std::vector<Eigen::Vector3d>& seeds, const OccupancyMap& map,
                                                   const FrontierTracker& tracker) {
  const double res = map.resolution();
  const double floor_z = tracker.bounds().min().z() + params_.min_height_m;
  std::vector<std::size_t> taken;  // cells grown in this call, their kTaken flag cleared at the end
  const auto admits = [&](const Eigen::Vector3d& p) {
    const std::size_t i = flagIndex(p);
    if (i == kOutside || (flags_[i] & (kOwned | kTaken)) || p.z() < floor_z || !tracker.isFrontier(p)) return false;
    flags_[i] |= kTaken;
    taken.push_back(i);
    return true;
  };
  std::vector<std::uint64_t> added;
  for (const Eigen::Vector3d& seed : seeds) {
    if (!admits(seed)) continue;
    std::vector<Eigen::Vector3d> cells{seed};
    for (std::size_t q = 0; q < cells.size(); ++q) {
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const Eigen::Vector3d n = cells[q] + res * Eigen::Vector3d(dx, dy, dz);
            if ((dx || dy || dz) && admits(n)) cells.push_back(n);
          }
    }
    if (cells.size() <= params_.min_cluster_cells) continue;
    for (TrackedFrontier& piece : splitAlongPrincipalAxis(makeFrontier(std::move(cells), params_.downsample_voxel_m),
                                                          params_.max_cluster_radius_xy_m, params_.downsample_voxel_m)) {
      piece.id = next_id_++;
      for (const Eigen::Vector3d& p : piece.cells) flags_[flagIndex(p)] |= kOwned;
      added.push_back(piece.id);
      clusters_.push_back(std::move(piece));
    }
  }
  for (const std::size_t i : taken) flags_[i] &= std::uint8_t(~kTaken);
  return added;
}

}  // namespace mapping
