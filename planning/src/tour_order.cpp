#include "planning/tour_order.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace planning {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Applies 2-opt (reverse a stretch) and Or-opt (move a stretch of 1–3 nodes elsewhere,
/// either way round) until no move shortens the tour. Costs are asymmetric, so every move is
/// evaluated on the whole tour.
void improve(const Eigen::MatrixXd& cost, std::vector<int>& tour) {
  const int n = int(tour.size());
  double best = tourCost(cost, tour);
  bool improved = true;
  while (improved) {
    improved = false;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        std::reverse(tour.begin() + i, tour.begin() + j + 1);
        const double c = tourCost(cost, tour);
        if (c < best - 1e-12) {
          best = c, improved = true;
        } else {
          std::reverse(tour.begin() + i, tour.begin() + j + 1);
        }
      }
    }
    for (int len = 1; len <= std::min(3, n - 1); ++len) {
      for (int i = 0; i + len <= n; ++i) {
        std::vector<int> rest(tour.begin(), tour.begin() + i);
        rest.insert(rest.end(), tour.begin() + i + len, tour.end());
        std::vector<int> stretch(tour.begin() + i, tour.begin() + i + len);
        for (int flip = 0; flip < 2; ++flip) {
          for (int p = 0; p <= int(rest.size()); ++p) {
            std::vector<int> cand = rest;
            cand.insert(cand.begin() + p, stretch.begin(), stretch.end());
            const double c = tourCost(cost, cand);
            if (c < best - 1e-12) best = c, tour = cand, improved = true;
          }
          std::reverse(stretch.begin(), stretch.end());
        }
        if (improved) break;
      }
      if (improved) break;
    }
  }
}

std::vector<int> nearestNeighbourTour(const Eigen::MatrixXd& cost) {
  const int n = int(cost.rows()) - 1;
  std::vector<int> tour;
  std::vector<bool> used(n + 1, false);
  int at = 0;
  for (int step = 0; step < n; ++step) {
    int next = -1;
    for (int j = 1; j <= n; ++j) {
      if (!used[j] && (next < 0 || cost(at, j) < cost(at, next))) next = j;
    }
    used[next] = true, tour.push_back(next), at = next;
  }
  return tour;
}

/// The sub-problem over node 0 and `nodes`; maps its tour back to the original indices.
std::vector<int> orderSubset(const Eigen::MatrixXd& cost, const std::vector<int>& nodes,
                             int exact_max, int restarts, std::uint32_t seed) {
  const int m = int(nodes.size());
  Eigen::MatrixXd sub(m + 1, m + 1);
  for (int a = 0; a <= m; ++a) {
    for (int b = 0; b <= m; ++b) sub(a, b) = cost(a ? nodes[a - 1] : 0, b ? nodes[b - 1] : 0);
  }
  std::vector<int> tour = orderTour(sub, exact_max, restarts, seed);
  for (int& v : tour) v = nodes[v - 1];
  return tour;
}

}  // namespace

double tourCost(const Eigen::MatrixXd& cost, const std::vector<int>& order) {
  double c = 0.0;
  int at = 0;
  for (int v : order) c += cost(at, v), at = v;
  return c;
}

std::vector<int> heldKarpTour(const Eigen::MatrixXd& cost) {
  const int n = int(cost.rows()) - 1;
  if (n > 16) throw std::invalid_argument("Held-Karp order limited to 16 nodes, got " + std::to_string(n));
  if (n <= 0) return {};
  const std::size_t full = (std::size_t(1) << n) - 1;
  // dp[mask * n + j]: cheapest path from node 0 through the nodes of mask, ending at j + 1.
  std::vector<double> dp((full + 1) * n, kInf);
  std::vector<std::int8_t> parent((full + 1) * n, -1);
  for (int j = 0; j < n; ++j) dp[(std::size_t(1) << j) * n + j] = cost(0, j + 1);
  for (std::size_t mask = 1; mask <= full; ++mask) {
    for (int j = 0; j < n; ++j) {
      const double here = dp[mask * n + j];
      if (!(mask >> j & 1) || here == kInf) continue;
      for (int k = 0; k < n; ++k) {
        if (mask >> k & 1) continue;
        const std::size_t next = (mask | (std::size_t(1) << k)) * n + k;
        const double c = here + cost(j + 1, k + 1);
        if (c < dp[next]) dp[next] = c, parent[next] = std::int8_t(j);
      }
    }
  }
  int end = 0;
  for (int j = 1; j < n; ++j) {
    if (dp[full * n + j] < dp[full * n + end]) end = j;
  }
  if (dp[full * n + end] == kInf) return nearestNeighbourTour(cost);  // no finite tour
  std::vector<int> tour;
  for (std::size_t mask = full; end >= 0;) {
    tour.push_back(end + 1);
    const int prev = parent[mask * n + end];
    mask &= ~(std::size_t(1) << end);
    end = prev;
  }
  std::reverse(tour.begin(), tour.end());
  return tour;
}

std::vector<int> heuristicTour(const Eigen::MatrixXd& cost, int restarts, std::uint32_t seed) {
  std::vector<int> best = nearestNeighbourTour(cost);
  improve(cost, best);
  double best_cost = tourCost(cost, best);
  std::mt19937 rng(seed);
  for (int r = 0; r < restarts; ++r) {
    std::vector<int> tour = best;
    std::shuffle(tour.begin(), tour.end(), rng);
    improve(cost, tour);
    const double c = tourCost(cost, tour);
    if (c < best_cost - 1e-12) best = tour, best_cost = c;
  }
  return best;
}

std::vector<int> orderTour(const Eigen::MatrixXd& cost, int exact_max, int restarts,
                           std::uint32_t seed) {
  if (cost.rows() != cost.cols() || cost.rows() < 1) {
    throw std::invalid_argument("tour cost matrix must be square with the vehicle as node 0");
  }
  return cost.rows() - 1 <= exact_max ? heldKarpTour(cost) : heuristicTour(cost, restarts, seed);
}

std::vector<int> orderForGainRate(const Eigen::MatrixXd& cost, const std::vector<double>& gains,
                                  double drop_ratio, int exact_max, int restarts,
                                  std::uint32_t seed, std::vector<int>& dropped) {
  std::vector<int> tour = orderTour(cost, exact_max, restarts, seed);
  bool reorder = false;
  while (tour.size() > 1 && drop_ratio > 0.0) {
    const double total = tourCost(cost, tour);
    double gain = 0.0;
    for (int v : tour) gain += gains[v];
    if (!(total > 0.0)) break;
    // The node with the lowest gain per second of detour, screened by splicing it out.
    double worst = kInf;
    int drop = -1;
    for (int i = 0; i < int(tour.size()); ++i) {
      std::vector<int> t = tour;
      t.erase(t.begin() + i);
      const double detour = total - tourCost(cost, t);
      const double rate = detour > 0.0 ? gains[tour[i]] / detour : kInf;
      if (rate < worst) worst = rate, drop = i;
    }
    if (!(worst < drop_ratio * gain / total)) break;
    dropped.push_back(tour[drop]);
    tour.erase(tour.begin() + drop);
    // The tour spliced is a good start: local moves re-order it between drops, and the kept
    // nodes are ordered afresh once at the end (a full order after every drop cost 3x as much
    // for 27 goals, BM_OrderForGainRate).
    improve(cost, tour);
    reorder = true;
  }
  return reorder ? orderSubset(cost, tour, exact_max, restarts, seed) : tour;
}

void startAtBestGainRate(const Eigen::MatrixXd& cost, const std::vector<double>& gains,
                         double min_leg_time, std::vector<int>& order) {
  if (order.empty()) return;
  auto rate = [&](int v) { return gains[v] / std::max(cost(0, v), min_leg_time); };
  const auto best = std::max_element(order.begin(), order.end(), [&](int a, int b) { return rate(a) < rate(b); });
  std::rotate(order.begin(), best, std::next(best));
}

}  // namespace planning
