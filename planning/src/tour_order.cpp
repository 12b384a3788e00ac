#include "planning/tour_order.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

namespace planning {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A sum of leg times with the missing legs (infinite cost) counted apart, so that a
/// difference of two sums stays finite. Fewer missing legs is cheaper, then less time.
struct Legs {
  int missing = 0;
  double time = 0.0;
  static Legs of(double cost) { return std::isinf(cost) ? Legs{1, 0.0} : Legs{0, cost}; }
  Legs operator+(const Legs& o) const { return {missing + o.missing, time + o.time}; }
  Legs operator-(const Legs& o) const { return {missing - o.missing, time - o.time}; }
  bool cheaperThan(const Legs& o) const {
    return missing != o.missing ? missing < o.missing : time < o.time - 1e-12;
  }
};

/// A tour's legs as prefix sums taken forward and backward, so that what a move changes costs
/// a few look-ups instead of a pass over the tour. Costs are asymmetric: a stretch flown the
/// other way round has its own cost.
class TourLegs {
 public:
  TourLegs(const Eigen::MatrixXd& cost, const std::vector<int>& tour) : cost_(cost), tour_(tour) { update(); }

  /// After the tour changed.
  void update() {
    const std::size_t n = tour_.size();
    forward_.assign(n, Legs{});
    backward_.assign(n, Legs{});
    for (std::size_t k = 1; k < n; ++k) {
      forward_[k] = forward_[k - 1] + leg(tour_[k - 1], tour_[k]);
      backward_[k] = backward_[k - 1] + leg(tour_[k], tour_[k - 1]);
    }
  }
  Legs leg(int from, int to) const { return Legs::of(cost_(from, to)); }
  /// The legs tour[i]→…→tour[j], i <= j.
  Legs forward(int i, int j) const { return forward_[j] - forward_[i]; }
  /// The same stretch flown tour[j]→…→tour[i].
  Legs backward(int i, int j) const { return backward_[j] - backward_[i]; }

 private:
  const Eigen::MatrixXd& cost_;
  const std::vector<int>& tour_;
  std::vector<Legs> forward_, backward_;
};

/// 2-opt: reverses every stretch tour[i..j] whose reversal makes the tour cheaper, in turn.
/// True if any was.
bool reverseStretches(TourLegs& legs, std::vector<int>& tour) {
  const int n = int(tour.size());
  // The leg from node `from` into position k; an open tour has none past its end.
  const auto into = [&](int from, int k) { return k < n ? legs.leg(from, tour[k]) : Legs{}; };
  bool improved = false;
  for (int i = 0; i < n; ++i) {
    const int before = i ? tour[i - 1] : 0;
    for (int j = i + 1; j < n; ++j) {
      const Legs now = legs.leg(before, tour[i]) + legs.forward(i, j) + into(tour[j], j + 1);
      const Legs reversed = legs.leg(before, tour[j]) + legs.backward(i, j) + into(tour[i], j + 1);
      if (!reversed.cheaperThan(now)) continue;
      std::reverse(tour.begin() + i, tour.begin() + j + 1);
      legs.update();
      improved = true;
    }
  }
  return improved;
}

/// Or-opt: the first stretch of 1–3 nodes (shortest first, then by position) that is cheaper
/// elsewhere in the tour, either way round, moves to its cheapest place. False if none is.
bool moveStretch(TourLegs& legs, std::vector<int>& tour) {
  const int n = int(tour.size());
  for (int len = 1; len <= std::min(3, n - 1); ++len) {
    for (int i = 0; i + len <= n; ++i) {
      const int m = n - len, last = i + len - 1, before = i ? tour[i - 1] : 0;
      const auto rest = [&](int q) { return q < i ? tour[q] : tour[q + len]; };  // the tour without the stretch
      // Cutting the stretch out joins its neighbours.
      Legs cut = Legs{} - legs.leg(before, tour[i]) - legs.forward(i, last);
      if (last + 1 < n) cut = cut + legs.leg(before, tour[last + 1]) - legs.leg(tour[last], tour[last + 1]);
      Legs best;  // the change of cost of the move chosen; none yet
      int best_flip = -1, best_place = -1;
      for (int flip = 0; flip < 2; ++flip) {
        const int head = flip ? tour[last] : tour[i], tail = flip ? tour[i] : tour[last];
        const Legs inner = flip ? legs.backward(i, last) : legs.forward(i, last);
        for (int p = 0; p <= m; ++p) {
          const int x = p ? rest(p - 1) : 0;
          Legs change = cut + legs.leg(x, head) + inner;
          if (p < m) change = change + legs.leg(tail, rest(p)) - legs.leg(x, rest(p));
          if (change.cheaperThan(best)) best = change, best_flip = flip, best_place = p;
        }
      }
      if (best_place < 0) continue;
      std::vector<int> stretch(tour.begin() + i, tour.begin() + i + len);
      if (best_flip) std::reverse(stretch.begin(), stretch.end());
      tour.erase(tour.begin() + i, tour.begin() + i + len);
      tour.insert(tour.begin() + best_place, stretch.begin(), stretch.end());
      legs.update();
      return true;
    }
  }
  return false;
}

/// Applies 2-opt and Or-opt moves until no move makes the tour cheaper: 2-opt passes while
/// they help, then one Or-opt move, and again.
void improve(const Eigen::MatrixXd& cost, std::vector<int>& tour) {
  TourLegs legs(cost, tour);
  bool improved = true;
  while (improved) improved = reverseStretches(legs, tour) || moveStretch(legs, tour);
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
