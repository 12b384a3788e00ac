#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace planning {

// The order of NBVs as an open asymmetric TSP: start at node 0 (the vehicle), visit every
// other node once, do not return. cost(i, j) is the flight time of the leg i→j (may differ
// from j→i: yaw); +infinity where there is no leg. Column 0 is never used.

/// Sum of the legs 0→order[0]→order[1]→...
double tourCost(const Eigen::MatrixXd& cost, const std::vector<int>& order);

/// The optimal open tour by Held–Karp dynamic programming, O(2^n n^2); n = cost.rows() - 1
/// must be <= 16. Returns the nodes 1..n in visiting order.
std::vector<int> heldKarpTour(const Eigen::MatrixXd& cost);

/// Nearest-neighbour construction plus `restarts` random starts (seeded), each improved by
/// 2-opt and Or-opt moves until no move helps; the best tour found. Where every tour misses a
/// leg, one that misses fewer counts as cheaper.
std::vector<int> heuristicTour(const Eigen::MatrixXd& cost, int restarts, std::uint32_t seed);

/// Exact when n <= exact_max, heuristic above.
std::vector<int> orderTour(const Eigen::MatrixXd& cost, int exact_max, int restarts,
                           std::uint32_t seed);

/// Gain for time. A node's marginal rate is its gain over its detour (the time saved by
/// splicing it out of the tour). While the lowest marginal rate is below `drop_ratio` times the
/// tour's mean rate (total gain / total time), that node is dropped and the rest re-ordered
/// by 2-opt and Or-opt moves; the kept nodes are then ordered as orderTour() orders them.
/// gains[i] is node i's gain (gains[0] ignored). Returns the kept nodes in order; `dropped`
/// receives the others, in the order they were dropped.
std::vector<int> orderForGainRate(const Eigen::MatrixXd& cost, const std::vector<double>& gains,
                                  double drop_ratio, int exact_max, int restarts,
                                  std::uint32_t seed, std::vector<int>& dropped);

/// Moves to the front of `order` the node of highest gain per second of its leg from node 0
/// (a leg counts at least min_leg_time, so that a node at the vehicle does not win by its
/// zero time alone); the other nodes keep their order.
void startAtBestGainRate(const Eigen::MatrixXd& cost, const std::vector<double>& gains,
                         double min_leg_time, std::vector<int>& order);

}  // namespace planning
