#pragma once
#include <Eigen/Core>
#include <vector>

#include "planning/path_planner.hpp"

namespace planning {

/// Flight times and paths between the vehicle (node 0) and K goals (nodes 1..K).
struct CostMatrix {
  std::vector<Eigen::Vector3d> positions;
  std::vector<double> yaws;
  /// time(i, j): flight time of the leg i→j, s (timed trajectory); +inf if none.
  Eigen::MatrixXd time;
  /// paths[i][j] for i < j (the leg j→i flies it backwards); empty if none.
  std::vector<std::vector<Path>> paths;
  /// estimated[i][j] for i < j: paths[i][j] is the straight leg, costed but neither checked
  /// nor planned (params().flown_nbvs > 0); check it, and plan it where blocked, before flying it.
  std::vector<std::vector<bool>> estimated;
  /// OMPL queries made to fill the matrix.
  int path_queries = 0;

  int size() const { return int(positions.size()); }
  /// The path of the leg i→j (empty if none).
  Path path(int i, int j) const;
  /// True if the leg i→j is an unplanned estimate (see `estimated`).
  bool isEstimated(int i, int j) const;
  /// Sets the leg i→j (and j→i, flown backwards) with its flight times; an empty path means
  /// no leg (+inf).
  void setLeg(int i, int j, Path path, bool is_estimate, const FlightLimits& limits);
};

/// Plans the pairs in parallel (`threads`), each query seeded by its pair so the result does
/// not depend on scheduling; a blocked straight leg is planned only for the screened pairs
/// (params().screen_neighbours). With a horizon (params().flown_nbvs) no leg is checked or
/// planned, the vehicle's included: each is its straight line, an estimate (a lower bound
/// where it is blocked), which the route checks and plans if it flies it.
/// Without a horizon a pair of goals without a path falls back to flying through the vehicle's
/// position (both legs from node 0 are known to be free). `vehicle_paths`, if given, holds the
/// paths 0→j already planned (entry 0 unused): they are reused, not replanned.
CostMatrix computeCostMatrix(const PathPlanner& planner, const std::vector<Eigen::Vector3d>& positions,
                             const std::vector<double>& yaws, int threads,
                             const std::vector<Path>* vehicle_paths = nullptr);

}  // namespace planning
