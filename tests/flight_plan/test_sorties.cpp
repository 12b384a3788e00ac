// Missions longer than one battery (issue 34): the split of a tour into sorties, on known
// costs against a greedy split, and `nbv plan`'s sorties over a strip of ground whose gaps are
// too far apart for one battery.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "flight_plan/flight_planning.hpp"
#include "flight_plan/sorties.hpp"
#include "plan_fixtures.hpp"

namespace {

namespace fs = std::filesystem;
using flight_plan::SplitLimits;
using flight_plan::TourCosts;
using flight_plan::TourRange;

/// NBVs on a line from the start, at these distances (m, in tour order), flown at 1 m/s with
/// `hold` s at each: a leg's time is its length. (On a line a sortie costs twice its farthest
/// NBV: without holds one sortie would always do.)
TourCosts onALine(const std::vector<double>& at, double hold) {
  TourCosts c;
  for (std::size_t i = 0; i < at.size(); ++i) {
    c.out.push_back(at[i]);
    c.back.push_back(at[i]);
    c.hold.push_back(hold);
    if (i + 1 < at.size()) c.between.push_back(std::abs(at[i + 1] - at[i]));
  }
  return c;
}

/// The simple split: each sortie takes the tour's next NBVs while they fit, then goes home.
std::vector<TourRange> greedySplit(const TourCosts& c, double budget) {
  std::vector<TourRange> out;
  for (std::size_t i = 0; i < c.size();) {
    std::size_t j = i + 1;
    while (j < c.size() && flight_plan::sortieTime(c, {i, j + 1}) <= budget) ++j;
    out.push_back({i, j});
    i = j;
  }
  return out;
}

double totalTime(const TourCosts& c, const std::vector<TourRange>& split, double swap) {
  double t = swap * double(split.size() - 1);
  for (const TourRange& r : split) t += flight_plan::sortieTime(c, r);
  return t;
}

void expectEveryNbvOnceInOrderWithinBudget(const TourCosts& c, const std::vector<TourRange>& split, double budget) {
  std::size_t next = 0;
  for (const TourRange& r : split) {
    EXPECT_EQ(r.first, next);
    EXPECT_LT(r.first, r.second);
    EXPECT_LE(flight_plan::sortieTime(c, r), budget + 1e-9);
    next = r.second;
  }
  EXPECT_EQ(next, c.size());
}

}  // namespace

TEST(SplitTour, BeatsTheGreedySplitOnAKnownTour) {
  // Two near NBVs, then a cluster far out: greedy packs the first far one with the near ones
  // and flies out again for the rest; the best split flies the near ones alone and the far
  // cluster in one sortie.
  const TourCosts c = onALine({10, 12, 50, 52, 54}, 10.0);
  const double budget = 140.0;
  const std::vector<TourRange> greedy = greedySplit(c, budget);
  expectEveryNbvOnceInOrderWithinBudget(c, greedy, budget);
  EXPECT_EQ(greedy, (std::vector<TourRange>{{0, 3}, {3, 5}}));
  const auto best = flight_plan::splitTour(c, {budget, 5, 0.0});
  ASSERT_TRUE(best);
  expectEveryNbvOnceInOrderWithinBudget(c, *best, budget);
  EXPECT_EQ(*best, (std::vector<TourRange>{{0, 2}, {2, 5}}));
  EXPECT_DOUBLE_EQ(totalTime(c, *best, 0.0), 44.0 + 138.0);
  EXPECT_DOUBLE_EQ(totalTime(c, greedy, 0.0), 130.0 + 128.0);
}

TEST(SplitTour, IsNeverWorseThanGreedyAndWeighsTheSwaps) {
  // Many tours on a line, each split both ways: the best is never worse than greedy.
  for (int seed = 1; seed <= 40; ++seed) {
    std::vector<double> at;
    for (int i = 0; i < 3 + seed % 7; ++i) at.push_back(5.0 + double((seed * 37 + i * 53) % 60));
    const TourCosts c = onALine(at, double(seed % 4) * 5.0);
    const double budget = 130.0 + double(seed % 4) * 10.0, swap = double(seed % 3) * 20.0;
    const auto best = flight_plan::splitTour(c, {budget, 99, swap});
    ASSERT_TRUE(best) << seed;
    expectEveryNbvOnceInOrderWithinBudget(c, *best, budget);
    EXPECT_LE(totalTime(c, *best, swap), totalTime(c, greedySplit(c, budget), swap) + 1e-9) << seed;
  }
  // Without swaps three sorties fly least (50 + 140 against 40 + 120 + 20 s); a 60 s swap
  // makes the two longer ones better (190 + 60 against 180 + 120 s).
  const TourCosts c = onALine({5, 15, 55, 35, 5}, 10.0);
  EXPECT_EQ(*flight_plan::splitTour(c, {140.0, 9, 0.0}), (std::vector<TourRange>{{0, 1}, {1, 4}, {4, 5}}));
  EXPECT_EQ(*flight_plan::splitTour(c, {140.0, 9, 60.0}), (std::vector<TourRange>{{0, 2}, {2, 5}}));
}

TEST(SplitTour, NothingFitsWhenAnNbvAloneIsOverBudgetOrTooFewBatteries) {
  EXPECT_FALSE(flight_plan::splitTour(onALine({10, 80}, 0.0), {100.0, 5, 0.0}));  // 160 s alone
  // 120 s in one sortie, 90 + 110 s in two.
  EXPECT_FALSE(flight_plan::splitTour(onALine({40, 45, 40}, 10.0), {115.0, 1, 0.0}));
  EXPECT_EQ(*flight_plan::splitTour(onALine({40, 45, 40}, 10.0), {115.0, 2, 0.0}),
            (std::vector<TourRange>{{0, 1}, {1, 3}}));
  EXPECT_TRUE(flight_plan::splitTour(onALine({}, 0.0), {100.0, 1, 0.0})->empty());
}

namespace {

/// A strip of ground 60 x 6 m at z = 1 m, 0.3 m spacing, with square holes 1.5 m wide at these x.
fs::path writeStrip(const fs::path& dir, const std::vector<double>& holes_x) {
  return plan_fixtures::writeGround(dir / "strip.xyz", 200, 20, [&](double x, double y) {
    return std::any_of(holes_x.begin(), holes_x.end(),
                       [&](double h) { return std::abs(x - h) < 0.75 && std::abs(y - 3.0) < 0.75; });
  });
}

/// plan_small.yaml's mission with more particles, a short reserve and a step budget (not a
/// wall-time one: both plans of a test find the same NBVs).
config::MissionConfig stripConfig() {
  config::MissionConfig c = plan_fixtures::smallConfig();
  c.mission.reserve_s = 10.0;
  c.particle.simulation.particle_count = 4000;
  c.particle.simulation.max_steps = 200;
  c.particle.simulation.max_time_ms = 0.0;
  return c;
}

/// A plan over the strip with gaps at x = 8, 30 and 52 m, the strip written into a fresh `dir`;
/// from (1, 1, 5), unless the test sets a landing site.
flight_plan::PlanRequest stripRequest(const fs::path& dir) {
  fs::remove_all(dir);
  flight_plan::PlanRequest request;
  request.cloud = writeStrip(dir, {8.0, 30.0, 52.0}).string();
  request.box = Eigen::AlignedBox3d(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(60, 6, 7));
  request.start = Eigen::Vector3d(1, 1, 5);
  request.config = stripConfig();
  return request;
}

}  // namespace

TEST(PlanSorties, GapsTooFarApartForOneBatteryAreFlownInSortiesEachWithinItsBattery) {
  const fs::path dir = fs::temp_directory_path() / "nbv_plan_sorties";
  flight_plan::PlanRequest request = stripRequest(dir);
  request.origin = flight_plan::GeodeticOrigin{52.0, 5.0, 10.0};
  // One battery that holds the whole tour first: its time, and the NBVs worth flying.
  request.config.mission.flight_time_budget_s = 2000.0;
  const flight_plan::PlannedFlight whole = flight_plan::planFlight(request);
  ASSERT_GE(whole.route.order.size(), 3u);
  // Then batteries too short for it: the tour is split, nothing left out.
  request.config.mission.flight_time_budget_s = 0.6 * whole.flight_time_s + request.config.mission.reserve_s;
  request.config.mission.batteries = 4;
  const flight_plan::PlannedFlight split = flight_plan::planFlight(request);
  ASSERT_GE(split.sorties.size(), 2u);
  std::multiset<int> flown;
  for (const flight_plan::PlannedSortie& s : split.sorties) {
    EXPECT_LE(s.flight_time_s, request.config.mission.flight_time_budget_s - request.config.mission.reserve_s + 1e-6);
    EXPECT_TRUE(s.violations.empty());
    // From the start and back to it.
    EXPECT_EQ(s.route.route.waypoints.front().position, split.start);
    EXPECT_LT((s.route.route.waypoints.back().position - split.start).norm(), 1e-9);
    flown.insert(s.route.order.begin(), s.route.order.end());
  }
  EXPECT_EQ(std::multiset<int>(whole.route.order.begin(), whole.route.order.end()), flown) << "each NBV once";
  EXPECT_TRUE(split.dropped.empty());

  flight_plan::writePlanOutputs(dir / "out", split, request);
  for (std::size_t k = 1; k <= split.sorties.size(); ++k) {
    for (const char* ext : {".plan", ".waypoints", ".kml", ".geojson", ".kmz"})
      EXPECT_TRUE(fs::exists(dir / "out" / ("mission-" + std::to_string(k) + ext))) << k << ext;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "mission.plan"));
  std::ifstream summary_file(dir / "out" / "plan_summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  ASSERT_EQ(summary["sorties"].size(), split.sorties.size());
  EXPECT_EQ(summary["sorties"][1]["files"][0], "mission-2.plan");
  EXPECT_NEAR(summary["total_time_s"].get<double>(),
              split.flight_time_s + double(split.sorties.size() - 1) * request.config.mission.battery_swap_s, 1e-6);
  std::ifstream route_file(dir / "out" / "route.json");
  EXPECT_EQ(nlohmann::json::parse(route_file)["sorties"].size(), split.sorties.size());
  fs::remove_all(dir);
}

TEST(PlanSorties, TooFewBatteriesLeaveTheLeastValuableOutWithTheReason) {
  const fs::path dir = fs::temp_directory_path() / "nbv_plan_sorties_few";
  flight_plan::PlanRequest request = stripRequest(dir);
  request.config.mission.flight_time_budget_s = 2000.0;
  const flight_plan::PlannedFlight whole = flight_plan::planFlight(request);
  request.config.mission.flight_time_budget_s = 0.6 * whole.flight_time_s + request.config.mission.reserve_s;
  request.config.mission.batteries = 2;
  const flight_plan::PlannedFlight split = flight_plan::planFlight(request);
  EXPECT_LE(split.sorties.size(), 2u);
  std::size_t flown = 0;
  for (const flight_plan::PlannedSortie& s : split.sorties) flown += s.route.order.size();
  EXPECT_EQ(flown + split.dropped.size(), split.nbvs.viewpoints.size()) << "each NBV flown or dropped";
  EXPECT_EQ(split.nbvs.viewpoints.size(), whole.nbvs.viewpoints.size());
  for (const flight_plan::DroppedView& d : split.dropped) {
    if (d.reason.find("mission.batteries") != std::string::npos) {
      fs::remove_all(dir);
      return;
    }
  }
  ADD_FAILURE() << "no NBV left out for the batteries";
  fs::remove_all(dir);
}

TEST(PlanSorties, EverySortieTakesOffAndLandsAtTheLandingSite) {
  const fs::path dir = fs::temp_directory_path() / "nbv_plan_sorties_landing";
  flight_plan::PlanRequest request = stripRequest(dir);
  request.start.reset();
  request.landing = Eigen::Vector3d(45, 1, 1);  // on the ground, far from the box's corner
  request.config.mission.flight_time_budget_s = 90.0;  // the whole tour takes 120 s
  request.config.mission.batteries = 4;
  const flight_plan::PlannedFlight f = flight_plan::planFlight(request);
  // Above the landing site at the take-off altitude, home on the ground under it.
  EXPECT_LT((f.start - Eigen::Vector3d(45, 1, 6)).norm(), 1e-9);
  EXPECT_NEAR(f.home.x(), 45.0, 1e-9);
  EXPECT_NEAR(f.home.y(), 1.0, 1e-9);
  EXPECT_LT(f.home.z(), 2.0);
  ASSERT_GE(f.sorties.size(), 2u);
  for (const flight_plan::PlannedSortie& s : f.sorties) {
    EXPECT_EQ(s.route.route.waypoints.front().position, f.start);
    EXPECT_LT((s.route.route.waypoints.back().position - f.start).norm(), 1e-9);
    EXPECT_EQ(s.flight->home, f.home);
  }
  fs::remove_all(dir);
}
