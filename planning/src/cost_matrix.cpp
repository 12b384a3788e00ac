#include "planning/cost_matrix.hpp"

#include <algorithm>
#include <atomic>
#include <limits>
#include <utility>

#include "parallel/parallel_for.hpp"
#include "planning/trajectory.hpp"

namespace planning {

namespace {

/// The seed of the query between nodes i and j: independent of which thread runs it.
std::uint32_t pairSeed(std::uint32_t seed, int i, int j) {
  return seed * 2654435761u + std::uint32_t(i) * 40503u + std::uint32_t(j) * 97u + 1u;
}

/// screened[i][j]: plan the pair even if its straight leg is blocked — j is among i's nearest
/// goals by the flight-time lower bound, or i among j's.
std::vector<std::vector<bool>> screenPairs(const PlanningParams& params,
                                           const std::vector<Eigen::Vector3d>& positions,
                                           const std::vector<double>& yaws) {
  const int n = int(positions.size());
  const int k = params.screen_neighbours;
  std::vector<std::vector<bool>> screened(n, std::vector<bool>(n, k == 0));
  for (int i = 1; i < n && k > 0; ++i) {
    std::vector<std::pair<double, int>> bound;
    for (int j = 1; j < n; ++j) {
      if (j == i) continue;
      bound.emplace_back(flightTimeLowerBound((positions[j] - positions[i]).norm(), yaws[j] - yaws[i],
                                              params.limits), j);
    }
    const int keep = std::min(k, int(bound.size()));
    std::partial_sort(bound.begin(), bound.begin() + keep, bound.end());
    for (int r = 0; r < keep; ++r) screened[i][bound[r].second] = screened[bound[r].second][i] = true;
  }
  return screened;
}

Path reversed(Path p) {
  std::reverse(p.begin(), p.end());
  return p;
}

}  // namespace

Path CostMatrix::path(int i, int j) const {
  return i < j ? paths[i][j] : reversed(paths[j][i]);
}

bool CostMatrix::isEstimated(int i, int j) const {
  return i < j ? estimated[i][j] : estimated[j][i];
}

void CostMatrix::setLeg(int i, int j, Path p, bool is_estimate, const FlightLimits& limits) {
  if (i > j) {
    std::swap(i, j);
    std::reverse(p.begin(), p.end());
  }
  paths[i][j] = std::move(p);
  estimated[i][j] = is_estimate;
  const double inf = std::numeric_limits<double>::infinity();
  time(i, j) = paths[i][j].empty() ? inf : legFlightTime(paths[i][j], yaws[i], yaws[j], limits);
  time(j, i) = paths[i][j].empty() ? inf : legFlightTime(path(j, i), yaws[j], yaws[i], limits);
}

CostMatrix computeCostMatrix(const PathPlanner& planner, const std::vector<Eigen::Vector3d>& positions,
                             const std::vector<double>& yaws, int threads,
                             const std::vector<Path>* vehicle_paths) {
  CostMatrix m;
  m.positions = positions;
  m.yaws = yaws;
  const int n = int(positions.size());
  m.paths.assign(n, std::vector<Path>(n));
  m.estimated.assign(n, std::vector<bool>(n, false));
  const bool horizon = planner.params().flown_nbvs > 0;
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (i == 0 && vehicle_paths != nullptr) {
        m.paths[0][j] = vehicle_paths->at(j);
      } else {
        pairs.emplace_back(i, j);
      }
    }
  }
  std::atomic<int> queries{0};
  if (horizon) {
    // A straight leg costs the same whether it is blocked or not, so none is checked here:
    // the route checks the few it flies.
    for (const auto& [i, j] : pairs) {
      m.paths[i][j] = {positions[i], positions[j]};
      m.estimated[i][j] = true;
    }
  } else {
    const std::vector<std::vector<bool>> screened = screenPairs(planner.params(), positions, yaws);
    parallel::parallelFor(pairs.size(), threads, [&](std::size_t k) {
      const auto [i, j] = pairs[k];
      if (!screened[i][j]) {
        if (planner.isMotionValid(positions[i], positions[j])) m.paths[i][j] = {positions[i], positions[j]};
        return;
      }
      ++queries;
      if (auto p = planner.plan(positions[i], positions[j], pairSeed(planner.params().seed, i, j))) {
        m.paths[i][j] = std::move(*p);
      }
    });
  }
  m.path_queries = queries;

  // Goals both reachable from the vehicle but not found from each other: via the vehicle.
  for (auto [i, j] : pairs) {
    if (i == 0 || !m.paths[i][j].empty() || m.paths[0][i].empty() || m.paths[0][j].empty()) continue;
    Path via = reversed(m.paths[0][i]);
    via.insert(via.end(), m.paths[0][j].begin() + 1, m.paths[0][j].end());
    m.paths[i][j] = std::move(via);
  }
  m.time = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) m.setLeg(i, j, m.paths[i][j], m.estimated[i][j], planner.params().limits);
  }
  return m;
}

}  // namespace planning
