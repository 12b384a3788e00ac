#pragma once
// NBV extraction from the information-gain grid: its cells merged into ranked gaps, a view
// position for each, and the paper's convergence rule on the ranking.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "colliders.hpp"
#include "nbv/params.hpp"
#include "nbv/viewpoint.hpp"

namespace nbv::detail {

/// One cell of G_IG with gain: count and the sum of the contact points that raised it.
struct CellGain {
  std::uint32_t cell;
  std::uint32_t count;
  float sx, sy, sz;
};

/// A gap: gain cells merged within merge_radius, with their summed count and the mean contact
/// point (the paper's NBV before a view position is found for it).
struct GapCluster {
  double gain = 0;
  Eigen::Vector3f gap = Eigen::Vector3f::Zero();
};

/// Every gap among the top candidate_cells gain cells (top-k without sorting the whole
/// grid), by falling gain.
std::vector<GapCluster> rankGaps(std::vector<CellGain> cells, const SimulationParams& params);

/// The NBVs of the best max_viewpoints gaps that have a view position (rank, gains, view).
std::vector<Viewpoint> placeViewpoints(const std::vector<GapCluster>& gaps, const SimulationParams& params,
                                       const Box& box, const ColliderSet& colliders,
                                       const Eigen::Vector3f& vehicle);

/// The paper's Fig. 7 rule: the normalised ranking stops changing.
class ConvergenceTracker {
 public:
  explicit ConvergenceTracker(const SimulationParams& params) : params_(params) {}
  /// Feeds the gaps of one check; true once the ranking was stable for stable_checks checks.
  bool update(const std::vector<GapCluster>& gaps, std::uint64_t gain_events);

 private:
  const SimulationParams& params_;
  std::vector<GapCluster> previous_;
  std::uint32_t stable_ = 0;
};

/// Per column of `grid` (x, y; x fastest): 1 where it lies outside the colliders' footprint:
/// reached from the grid's side through columns more than one column from any collider's
/// (4-neighbours), or near such a column: within the cloud's rim, the columns where a particle
/// pouring off the edge last touched a collider (a floor hit counts there). A gap's columns
/// are enclosed by colliders: 0.
std::vector<std::uint8_t> openColumns(const GridGeometry& grid, const std::vector<Float4>& colliders,
                                      const SimulationParams& params);

/// `cells` (linear on `grid`) less those in an open column.
void dropOpenColumns(std::vector<CellGain>& cells, const GridGeometry& grid, const std::vector<std::uint8_t>& open);

}  // namespace nbv::detail
