#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <unordered_map>
#include <vector>

#include "sim_world/sensor.hpp"
#include "sim_world/world.hpp"

namespace sim_world {

/// How coverage is measured against a world's ground truth (the mission YAML loads these).
struct CoverageParams {
  double samples_per_m2 = 10.0;  ///< ground-truth surface samples per m^2 of visible surface
  double tau = 0.2;              ///< m, a sample is covered once an observed point lies within tau
  double voxel_size = 0.5;       ///< m, edge of the box's ground-truth voxels
  unsigned seed = 1;             ///< draws the surface samples
};

/// The share of the truth a map has captured. Surface coverage: the share of ground-truth
/// surface samples within tau of an observed point, accumulated over every observe() call
/// (so it grows over time as scans come in). Volumetric coverage: the share of the box's
/// ground-truth voxels - free ones, ones holding surface and solid ones next to free space,
/// not ones buried deeper inside solids - that the map knows (as occupied or free), asked of
/// the map through a callback.
class Coverage {
 public:
  explicit Coverage(const World& world, CoverageParams params = {});

  /// Marks the samples within tau of any of these points as covered.
  void observe(const std::vector<Eigen::Vector3d>& points);
  /// The end points of the scan's hits.
  void observe(const SensorScan& scan);
  /// Forgets what was observed.
  void reset();
  /// Indices (into samples()) of the covered samples: what a checkpoint keeps.
  std::vector<std::uint32_t> coveredSamples() const;
  /// Marks these samples covered (a resumed run); throws std::invalid_argument on an index
  /// past samples().
  void markCovered(const std::vector<std::uint32_t>& indices);

  double surface() const;  ///< in [0, 1]
  double volumetric(const std::function<bool(const Eigen::Vector3d&)>& map_knows) const;  ///< in [0, 1]

  const std::vector<Eigen::Vector3d>& samples() const { return samples_; }
  /// Centres of the ground-truth voxels volumetric() asks about.
  const std::vector<Eigen::Vector3d>& voxelCentres() const { return voxels_; }
  std::size_t coveredCount() const { return covered_count_; }
  /// Bytes held: the samples, their lookup grid and the voxel centres.
  std::size_t memoryBytes() const;

 private:
  static std::int64_t cellKey(const Eigen::Vector3i& cell);
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const;

  CoverageParams params_;
  Eigen::Vector3d origin_;
  std::vector<Eigen::Vector3d> samples_;
  std::vector<char> covered_;
  std::size_t covered_count_ = 0;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid_;  // tau cells -> samples
  std::vector<Eigen::Vector3d> voxels_;
};

}  // namespace sim_world
