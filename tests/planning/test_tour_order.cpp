#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

#include "planning/tour_order.hpp"
#include "planning/trajectory.hpp"

using namespace planning;

namespace {

/// A random instance: the vehicle and n NBVs scattered in a 60 m box with random headings;
/// cost = flight time of the straight leg (asymmetric through the yaw turn into each NBV).
Eigen::MatrixXd randomInstance(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 60.0), uy(-M_PI, M_PI);
  std::vector<Eigen::Vector3d> p(n + 1);
  std::vector<double> yaw(n + 1);
  for (int i = 0; i <= n; ++i) p[i] = {u(rng), u(rng), u(rng) / 4}, yaw[i] = uy(rng);
  const FlightLimits lim{2.0, 2.0, 0.3};
  Eigen::MatrixXd c(n + 1, n + 1);
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) c(i, j) = legFlightTime({p[i], p[j]}, yaw[i], yaw[j], lim);
  }
  return c;
}

double bruteForceBest(const Eigen::MatrixXd& c) {
  std::vector<int> perm(c.rows() - 1);
  std::iota(perm.begin(), perm.end(), 1);
  double best = std::numeric_limits<double>::infinity();
  do best = std::min(best, tourCost(c, perm));
  while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

bool isPermutation(std::vector<int> order, int n) {
  std::sort(order.begin(), order.end());
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 1);
  return order == all;
}

}  // namespace

TEST(TourOrder, HeldKarpIsOptimalAgainstBruteForce) {
  std::mt19937 rng(17);
  for (int inst = 0; inst < 200; ++inst) {
#if defined(__SANITIZE_ADDRESS__)
    const int n = 1 + inst % 8;  // brute force of 9! is slow under the sanitizers
#else
    const int n = 1 + inst % 9;
#endif
    const Eigen::MatrixXd c = randomInstance(n, rng);
    const std::vector<int> order = heldKarpTour(c);
    ASSERT_TRUE(isPermutation(order, n));
    EXPECT_NEAR(tourCost(c, order), bruteForceBest(c), 1e-9) << "instance " << inst << ", n = " << n;
  }
}

TEST(TourOrder, HeuristicIsWithinTwoPercentOfHeldKarp) {
  std::mt19937 rng(23);
  double worst = 0.0;
  for (int inst = 0; inst < 60; ++inst) {
    const int n = 6 + inst % 7;  // 6..12
    const Eigen::MatrixXd c = randomInstance(n, rng);
    const std::vector<int> h = heuristicTour(c, 8, std::uint32_t(inst));
    ASSERT_TRUE(isPermutation(h, n));
    const double gap = tourCost(c, h) / tourCost(c, heldKarpTour(c)) - 1.0;
    EXPECT_LE(gap, 0.02) << "instance " << inst << ", n = " << n;
    worst = std::max(worst, gap);
  }
  RecordProperty("worst_gap_percent", std::to_string(100.0 * worst));
}

TEST(TourOrder, LargeTourIsAPermutationAndNoWorseThanNearestNeighbour) {
  std::mt19937 rng(5);
  const Eigen::MatrixXd c = randomInstance(25, rng);
  const std::vector<int> h = orderTour(c, 12, 2, 1);
  ASSERT_TRUE(isPermutation(h, 25));
  EXPECT_LE(tourCost(c, h), tourCost(c, heuristicTour(c, 0, 1)) + 1e-9);
  EXPECT_EQ(h, orderTour(c, 12, 2, 1));  // deterministic for a seed
}

// The local search prices its moves by what they change; every move, priced here on the whole
// tour, must find nothing cheaper in what it returns.
TEST(TourOrder, NoReversalOrMovedStretchShortensTheHeuristicTour) {
  std::mt19937 rng(31);
  for (int inst = 0; inst < 40; ++inst) {
    const int n = 14 + inst % 17;  // 14..30, beyond the exact order
    const Eigen::MatrixXd c = randomInstance(n, rng);
    const std::vector<int> tour = heuristicTour(c, 0, std::uint32_t(inst));
    ASSERT_TRUE(isPermutation(tour, n));
    const double cost = tourCost(c, tour);
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        std::vector<int> t = tour;
        std::reverse(t.begin() + i, t.begin() + j + 1);
        EXPECT_GE(tourCost(c, t), cost - 1e-9) << "instance " << inst << ": reversing " << i << ".." << j;
      }
    }
    for (int len = 1; len <= 3; ++len) {
      for (int i = 0; i + len <= n; ++i) {
        std::vector<int> stretch(tour.begin() + i, tour.begin() + i + len), rest = tour;
        rest.erase(rest.begin() + i, rest.begin() + i + len);
        for (int flip = 0; flip < 2; ++flip, std::reverse(stretch.begin(), stretch.end())) {
          for (std::size_t p = 0; p <= rest.size(); ++p) {
            std::vector<int> t = rest;
            t.insert(t.begin() + std::ptrdiff_t(p), stretch.begin(), stretch.end());
            EXPECT_GE(tourCost(c, t), cost - 1e-9)
                << "instance " << inst << ": moving " << len << " from " << i << " to " << p << (flip ? " reversed" : "");
          }
        }
      }
    }
  }
}

TEST(TourOrder, WhereNoTourHasEveryLegTheHeuristicLeavesOutFewest) {
  // Nothing leaves node 1 and nothing but the vehicle reaches it, and 2 -> 3 is missing too:
  // every tour misses a leg. Nearest neighbour takes 1, 2, 3 (two missing); 1, 3, 2 misses one.
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd c(4, 4);
  c << 0, 1, 2, 3,
       0, 0, inf, inf,
       0, inf, 0, inf,
       0, inf, 1, 0;
  EXPECT_EQ(heuristicTour(c, 0, 1), (std::vector<int>{1, 3, 2}));
}

TEST(TourOrder, GainRateDropsTheNbvNotWorthTheDetour) {
  // Three NBVs in a row 10 m apart, and one far off the line with a tiny gain.
  std::vector<Eigen::Vector3d> p{{0, 0, 0}, {10, 0, 0}, {20, 0, 0}, {30, 0, 0}, {15, 80, 0}};
  std::vector<double> gains{0, 10, 10, 10, 0.5};
  const FlightLimits lim;
  Eigen::MatrixXd c(5, 5);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) c(i, j) = legFlightTime({p[i], p[j]}, 0, 0, lim);
  }
  std::vector<int> dropped;
  const std::vector<int> order = orderForGainRate(c, gains, 0.5, 12, 0, 1, dropped);
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(dropped, (std::vector<int>{4}));
  // Worth it when its gain is large.
  gains[4] = 100;
  dropped.clear();
  EXPECT_EQ(orderForGainRate(c, gains, 0.5, 12, 0, 1, dropped).size(), 4u);
  EXPECT_TRUE(dropped.empty());
  // Ratio 0 keeps everything.
  gains[4] = 0.5;
  EXPECT_EQ(orderForGainRate(c, gains, 0.0, 12, 0, 1, dropped).size(), 4u);
}

TEST(TourOrder, GainRateOrdersTheKeptNbvsOptimally) {
  // Between drops the tour is only re-ordered by local moves; the kept NBVs are then ordered
  // afresh, so their tour is the optimal one over them.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> lg(0.0, 5.0);
  int instances_with_drops = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::MatrixXd c = randomInstance(15, rng);
    std::vector<double> gains{0.0};
    for (int i = 1; i <= 15; ++i) gains.push_back(std::exp(lg(rng)));
    std::vector<int> dropped;
    const std::vector<int> kept = orderForGainRate(c, gains, 0.5, 16, 0, 1, dropped);
    ASSERT_EQ(kept.size() + dropped.size(), 15u);
    instances_with_drops += !dropped.empty();
    std::vector<int> nodes = kept;
    std::sort(nodes.begin(), nodes.end());
    Eigen::MatrixXd sub(nodes.size() + 1, nodes.size() + 1);
    for (std::size_t a = 0; a <= nodes.size(); ++a) {
      for (std::size_t b = 0; b <= nodes.size(); ++b) sub(a, b) = c(a ? nodes[a - 1] : 0, b ? nodes[b - 1] : 0);
    }
    EXPECT_NEAR(tourCost(c, kept), tourCost(sub, heldKarpTour(sub)), 1e-9) << "trial " << trial;
  }
  EXPECT_GE(instances_with_drops, 10);
}

TEST(TourOrder, TheFirstGoalIsTheOneWhoseLegPaysBest) {
  // Legs from the vehicle of 5, 10, 15 and 0 s; node 4 stands at the vehicle.
  Eigen::MatrixXd c = Eigen::MatrixXd::Constant(5, 5, 1.0);
  c(0, 1) = 5, c(0, 2) = 10, c(0, 3) = 15, c(0, 4) = 0;
  std::vector<double> gains{0, 1, 10, 10, 0.2};  // per second: 0.2, 1, 0.67, 0.4 (over 0.5 s)
  std::vector<int> order{4, 1, 2, 3};
  startAtBestGainRate(c, gains, 0.5, order);
  EXPECT_EQ(order, (std::vector<int>{2, 4, 1, 3}));  // the rest keep their order
  // The node at the vehicle wins once its gain over the shortest leg time is the best.
  gains[4] = 1.0;
  order = {1, 2, 3, 4};
  startAtBestGainRate(c, gains, 0.5, order);
  EXPECT_EQ(order, (std::vector<int>{4, 1, 2, 3}));
  order.clear();
  startAtBestGainRate(c, gains, 0.5, order);
  EXPECT_TRUE(order.empty());
}

TEST(TourOrder, EdgeCasesAndBadInput) {
  EXPECT_TRUE(heldKarpTour(Eigen::MatrixXd::Zero(1, 1)).empty());
  EXPECT_THROW(heldKarpTour(Eigen::MatrixXd::Zero(18, 18)), std::invalid_argument);
  EXPECT_THROW(orderTour(Eigen::MatrixXd::Zero(2, 3), 12, 0, 1), std::invalid_argument);
}
