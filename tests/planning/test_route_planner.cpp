#include <gtest/gtest.h>

#include <atomic>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <stdexcept>

#include "planning/cost_matrix.hpp"
#include "planning/route_json.hpp"
#include "planning/route_planner.hpp"
#include "planning/route_validator.hpp"
#include "planning/trajectory.hpp"
#include "planning_world.hpp"

using namespace planning;
using namespace planning_test;

namespace {

/// NBVs at random free, in-box view positions looking at a point 2 m away.
std::vector<nbv::Viewpoint> randomNbvs(const PathPlanner& planner, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0, 16), uz(0, 6), uy(-M_PI, M_PI);
  std::vector<nbv::Viewpoint> out;
  while (int(out.size()) < n) {
    const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
    if (!planner.isValid(p)) continue;
    const double yaw = uy(rng);
    nbv::Viewpoint v;
    v.rank = int(out.size()) + 1;
    v.gain = 100.0 / v.rank;
    v.view_position = p.cast<float>();
    v.yaw = float(yaw);
    v.gap = (p + 2.0 * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0)).cast<float>();
    out.push_back(v);
  }
  return out;
}

Eigen::Vector3d freePoint(const PathPlanner& planner, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0, 16), uz(0, 6);
  for (;;) {
    const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
    if (planner.isValid(p)) return p;
  }
}

/// Every segment of the route is free in the map and clear of the analytic world.
void expectCollisionFree(const mapping::CollisionModel& model, const Route& route) {
  for (std::size_t i = 1; i < route.waypoints.size(); ++i) {
    const Waypoint &u = route.waypoints[i - 1], &w = route.waypoints[i];
    EXPECT_GE(w.t, u.t);
    EXPECT_TRUE(model.isSegmentFree(u.position, w.position, 0.05)) << "segment " << i;
    for (int k = 0; k <= 20; ++k) {
      const Eigen::Vector3d p = u.position + (w.position - u.position) * (k / 20.0);
      ASSERT_GT(clearance(p), vehicle().size.x() + vehicle().safety_margin - 0.01) << "segment " << i;
    }
  }
}

std::vector<int> nbvRanks(const Route& route) {
  std::vector<int> ranks;
  for (const Waypoint& w : route.waypoints) {
    if (w.nbv_rank) ranks.push_back(*w.nbv_rank);
  }
  return ranks;
}

}  // namespace

TEST(PlanRoute, VisitsEveryReachableNbvOnACollisionFreeTimedRoute) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  const PathPlanner planner(model, params());
  const auto nbvs = randomNbvs(planner, 8, 3);
  const Eigen::Vector3d start = freePoint(planner, 99);
  const RoutePlan plan = planRoute(model, start, 0.3, nbvs, params());

  ASSERT_FALSE(plan.route.waypoints.empty());
  EXPECT_EQ(plan.route.waypoints.front().position, start);
  EXPECT_EQ(plan.route.waypoints.front().t, 0.0);
  std::set<int> seen(plan.order.begin(), plan.order.end());
  for (const DroppedNbv& d : plan.dropped) {
    EXPECT_FALSE(d.reason.empty());
    seen.insert(d.rank);
  }
  EXPECT_EQ(seen.size(), nbvs.size());  // each NBV either flown to or dropped with a reason
  EXPECT_GE(plan.order.size(), 7u);

  expectCollisionFree(model, plan.route);
  for (const Waypoint& w : plan.route.waypoints) {
    if (!w.nbv_rank) continue;
    const nbv::Viewpoint& v = nbvs[*w.nbv_rank - 1];
    EXPECT_TRUE(seesGap(map(), w.position, v.gap.cast<double>()));
    const Eigen::Vector3d d = v.gap.cast<double>() - w.position;
    EXPECT_NEAR(std::remainder(w.yaw - std::atan2(d.y(), d.x()), 2 * M_PI), 0.0, 1e-4);
  }
  EXPECT_EQ(nbvRanks(plan.route), plan.order);
  EXPECT_EQ(plan.ordered, int(plan.order.size()));  // no horizon: the whole tour is flown
  EXPECT_NEAR(plan.route.flight_time_s, plan.route.waypoints.back().t, 1e-12);
  EXPECT_GT(plan.timings.total_ms, 0.0);

  // Deterministic for a seed, on any number of threads (every query has its own seed).
  for (int threads : {1, 3, 0}) {
    PlanningParams p = params();
    p.threads = threads;
    const RoutePlan again = planRoute(model, start, 0.3, nbvs, p);
    EXPECT_EQ(again.order, plan.order) << threads << " threads";
    ASSERT_EQ(again.route.waypoints.size(), plan.route.waypoints.size()) << threads << " threads";
    for (std::size_t k = 0; k < plan.route.waypoints.size(); ++k) {
      EXPECT_EQ(again.route.waypoints[k].position, plan.route.waypoints[k].position) << threads << " threads";
    }
  }
}

TEST(CostMatrix, WithAHorizonCostsEveryLegByItsStraightLineWithoutCheckingIt) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  PlanningParams p = params();
  p.flown_nbvs = 1;
  const PathPlanner planner(model, p);
  std::vector<Eigen::Vector3d> positions;
  for (unsigned s = 0; s < 10; ++s) positions.push_back(freePoint(planner, 40 + s));
  const CostMatrix m = computeCostMatrix(planner, positions, std::vector<double>(positions.size(), 0.0), 2);
  EXPECT_EQ(m.path_queries, 0);
  int blocked = 0;
  for (int i = 0; i < m.size(); ++i) {
    for (int j = i + 1; j < m.size(); ++j) {
      EXPECT_TRUE(m.isEstimated(i, j)) << i << "-" << j;  // the vehicle's legs too
      EXPECT_TRUE(m.isEstimated(j, i)) << j << "-" << i;
      EXPECT_EQ(m.path(i, j), (Path{positions[i], positions[j]}));
      EXPECT_DOUBLE_EQ(m.time(i, j), legFlightTime(m.path(i, j), 0.0, 0.0, p.limits));
      blocked += !planner.isMotionValid(positions[i], positions[j]);
    }
  }
  EXPECT_GT(blocked, 0) << "the room's clutter blocks some straight legs, costed as the others";
}

TEST(PlanRoute, WithAHorizonFliesTheFirstNbvsOfTheTourOnPlannedLegs) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  PlanningParams p = params();
  const PathPlanner planner(model, p);
  const auto nbvs = randomNbvs(planner, 8, 3);
  const Eigen::Vector3d start = freePoint(planner, 99);
  const int reachable = planRoute(model, start, 0.3, nbvs, p).ordered;
  for (int horizon : {1, 3, 8}) {
    p.flown_nbvs = horizon;
    const RoutePlan plan = planRoute(model, start, 0.3, nbvs, p);
    EXPECT_EQ(plan.ordered, reachable) << horizon;  // the same NBVs take part in the order
    EXPECT_EQ(int(plan.order.size()), std::min(horizon, reachable)) << horizon;
    EXPECT_EQ(nbvRanks(plan.route), plan.order) << horizon;
    expectCollisionFree(model, plan.route);  // estimated legs within the horizon were planned
  }
}

TEST(PlanRoute, WithAHorizonPlansOnlyTheVehicleLegsTheOrderPicks) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  PlanningParams p = params();
  const PathPlanner planner(model, p);
  const auto nbvs = randomNbvs(planner, 12, 7);
  const Eigen::Vector3d start = freePoint(planner, 99);
  const RoutePlan whole = planRoute(model, start, 0.3, nbvs, p);
  EXPECT_GE(whole.path_queries, whole.ordered);  // without a horizon every vehicle leg is planned
  p.flown_nbvs = 1;
  const RoutePlan first = planRoute(model, start, 0.3, nbvs, p);
  ASSERT_EQ(first.order.size(), 1u);
  EXPECT_LE(first.path_queries, 3) << "of " << whole.path_queries << " without a horizon";
  expectCollisionFree(model, first.route);
}

namespace {

/// Two scanned rooms side by side (16 x 8 x 4 m), a wall from floor to ceiling between them at
/// x = 8 with a door `door` m wide at the far end (y = 8 - door .. 8); 0 = sealed.
struct TwoRooms {
  synthetic::World world;
  mapping::OccupancyMap map;
  mapping::CollisionModel model;
  PlanningParams params;

  explicit TwoRooms(double door)
      : world{{0, 0, 0}, {16, 8, 4}, {{{7.6, 0, 0}, {8.4, 8 - door, 4}}}},
        map(synthetic::scanWorld(world, synthetic::scanOrigins(world, 4, 2, 2.0), kRays, 0.25)),
        model(map, vehicle(), mapping::UnknownPolicy::Pessimistic),
        params(planning_test::params()) {
    params.box_min = world.lo, params.box_max = world.hi;
    params.time_budget_s = 0.2;
  }

  /// An NBV viewing the floor below `view`.
  static nbv::Viewpoint goal(int rank, const Eigen::Vector3f& view) {
    nbv::Viewpoint v;
    v.rank = rank, v.gain = 1.0, v.view_position = view, v.gap = view - Eigen::Vector3f(0, 0, 1.5f);
    return v;
  }

  void expectCollisionFree(const Route& route) const {
    for (std::size_t i = 1; i < route.waypoints.size(); ++i) {
      EXPECT_TRUE(model.isSegmentFree(route.waypoints[i - 1].position, route.waypoints[i].position, 0.05)) << i;
    }
  }
};

}  // namespace

TEST(PlanRoute, DropsAGoalBehindASealedWallAndFliesToTheNext) {
  TwoRooms rooms(0.0);
  // Beyond the wall and nearest: the tour of least time starts there.
  const std::vector<nbv::Viewpoint> nbvs{TwoRooms::goal(1, {10, 4, 2}), TwoRooms::goal(2, {1, 1, 2}),
                                         TwoRooms::goal(3, {1, 7, 2})};
  for (int horizon : {0, 1}) {
    rooms.params.flown_nbvs = horizon;
    const RoutePlan plan = planRoute(rooms.model, {6, 4, 2}, 0.0, nbvs, rooms.params);
    ASSERT_EQ(plan.dropped.size(), 1u) << horizon;
    EXPECT_EQ(plan.dropped[0].rank, 1) << horizon;
    EXPECT_NE(plan.dropped[0].reason.find("unreachable"), std::string::npos) << horizon;
    ASSERT_FALSE(plan.order.empty()) << horizon;
    EXPECT_NE(plan.order.front(), 1) << horizon;
    rooms.expectCollisionFree(plan.route);
  }
}

// A search called off gives up: through the door it finds the way, called off before it
// starts it finds none (as a search of a position after the winner among alternatives).
TEST(PathPlanner, ASearchCalledOffFindsNoPath) {
  TwoRooms rooms(3.0);
  const PathPlanner planner(rooms.model, rooms.params);
  const Eigen::Vector3d a(6, 1, 2), b(10, 1, 2);
  ASSERT_FALSE(planner.isMotionValid(a, b));
  const std::atomic<bool> go{false}, stop{true};
  EXPECT_TRUE(planner.plan(a, b, 7, go).has_value());
  EXPECT_FALSE(planner.plan(a, b, 7, stop).has_value());
}

TEST(PlanRoute, WithAHorizonOrdersAgainWhenThePlannedLegIsLongerThanItsEstimate) {
  TwoRooms rooms(3.0);
  // Through the wall the goal beyond it is 4 m away and first in the tour of least time
  // (4 + 9 m against 5 + 9 m); through the door it is about 12 m away, and the goal in this
  // room comes first.
  const std::vector<nbv::Viewpoint> nbvs{TwoRooms::goal(1, {10, 1, 2}), TwoRooms::goal(2, {1, 1, 2})};
  rooms.params.flown_nbvs = 1;
  const RoutePlan plan = planRoute(rooms.model, {6, 1, 2}, 0.0, nbvs, rooms.params);
  EXPECT_EQ(plan.order, std::vector<int>{2});
  EXPECT_GE(plan.path_queries, 1) << "the leg through the door was planned";
  EXPECT_TRUE(plan.dropped.empty());
  rooms.expectCollisionFree(plan.route);
}

// Three goals beyond the wall look nearest and each, planned through the door, loses to the
// next. The fourth, by the door, looks farther but is nearest through it and wins. With spare
// threads the legs the order asks for next are searched ahead: the route is the same as with
// one search at a time.
TEST(PlanRoute, LegsSearchedAheadGiveTheSameRouteAsOneAtATime) {
  TwoRooms rooms(3.0);
  std::vector<nbv::Viewpoint> nbvs;
  for (const Eigen::Vector3f& view : {Eigen::Vector3f(9.5F, 1, 2), Eigen::Vector3f(9.5F, 2.5F, 2),
                                      Eigen::Vector3f(9.5F, 1, 3), Eigen::Vector3f(9.5F, 6.5F, 2)}) {
    nbvs.push_back(TwoRooms::goal(int(nbvs.size()) + 1, view));
  }
  nbvs.push_back(TwoRooms::goal(5, {1, 1, 2}));  // in this room, 5 m away and of little gain
  nbvs.back().gain = 0.3;
  rooms.params.flown_nbvs = 1;
  rooms.params.first_goal_by_gain_rate = true;
  std::vector<RoutePlan> plans;
  for (int threads : {1, 16}) {  // no search ahead; four goals searched ahead
    rooms.params.threads = threads;
    plans.push_back(planRoute(rooms.model, {6, 1, 2}, 0.0, nbvs, rooms.params));
  }
  const RoutePlan &one = plans[0], &ahead = plans[1];
  EXPECT_EQ(one.order, std::vector<int>{4});
  EXPECT_EQ(one.path_queries, 4) << "each leg through the door was planned";
  EXPECT_EQ(ahead.order, one.order);
  EXPECT_EQ(ahead.path_queries, one.path_queries);
  EXPECT_EQ(ahead.dropped.size(), one.dropped.size());
  ASSERT_EQ(ahead.route.waypoints.size(), one.route.waypoints.size());
  for (std::size_t i = 0; i < one.route.waypoints.size(); ++i) {
    EXPECT_EQ(ahead.route.waypoints[i].position, one.route.waypoints[i].position) << i;
  }
  rooms.expectCollisionFree(ahead.route);
}

TEST(PlanRoute, MovesAViewInCollisionAndDropsOneThatCannotBeFixed) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  const PathPlanner planner(model, params());
  // Find a pillar face with free space in front of it; put the view just inside the pillar.
  const synthetic::Box& pillar = world().obstacles.front();
  const Eigen::Vector3d c = 0.5 * (pillar.lo + pillar.hi);
  nbv::Viewpoint bad;
  bool found = false;
  for (const Eigen::Vector3d& dir : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0),
                                    Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0)}) {
    const double half = std::abs(dir.dot(pillar.hi - pillar.lo)) / 2;
    const Eigen::Vector3d view = c + dir * (half + 0.1), gap = c + dir * (half + 2.5);
    if (planner.isValid(view + dir * 1.0) && !planner.isValid(view)) {
      bad.rank = 1, bad.view_position = view.cast<float>(), bad.gap = gap.cast<float>();
      found = true;
      break;
    }
  }
  ASSERT_TRUE(found);
  nbv::Viewpoint hopeless;  // under the floor: never scanned, more than 2 m from free space
  hopeless.rank = 2;
  hopeless.view_position = Eigen::Vector3f(8, 8, -3.0f);
  hopeless.gap = Eigen::Vector3f(8, 8, -3.5f);
  auto p = params();
  p.box_min.z() = -6.0;
  const RoutePlan plan = planRoute(model, freePoint(planner, 5), 0.0, {bad, hopeless}, p);
  ASSERT_EQ(plan.order, std::vector<int>{1});
  const Waypoint& arrival = plan.route.waypoints.back();
  EXPECT_EQ(arrival.nbv_rank, 1);
  EXPECT_LE((arrival.position - bad.view_position.cast<double>()).norm(), p.goal_search_radius_m + 1e-9);
  EXPECT_TRUE(model.isFree(arrival.position));
  ASSERT_EQ(plan.dropped.size(), 1u);
  EXPECT_EQ(plan.dropped[0].rank, 2);
  EXPECT_NE(plan.dropped[0].reason.find("no free position"), std::string::npos);
}

TEST(PlanRoute, VehicleInCollisionIsAClearError) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  const synthetic::Box& pillar = world().obstacles.front();
  try {
    planRoute(model, 0.5 * (pillar.lo + pillar.hi), 0.0, {}, params());
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("in collision"), std::string::npos) << e.what();
  }
}

TEST(RouteJson, WritesTheIssueFormatAtomically) {
  const mapping::CollisionModel model(map(), vehicle(), mapping::UnknownPolicy::Pessimistic);
  const PathPlanner planner(model, params());
  const RoutePlan plan = planRoute(model, freePoint(planner, 8), 0.0, randomNbvs(planner, 3, 4), params());
  const std::string file = ::testing::TempDir() + "route_test.json";
  writeRouteJson(file, plan, vehicle());
  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(j["vehicle"]["radius"].get<double>(), 0.3);
  EXPECT_EQ(j["waypoints"].size(), plan.route.waypoints.size());
  EXPECT_TRUE(j["waypoints"][0]["nbv"].is_null());
  EXPECT_EQ(j["waypoints"].back()["nbv"].get<int>(), plan.order.back());
  EXPECT_EQ(j["waypoints"][0]["position"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["flight_time_s"].get<double>(), plan.route.flight_time_s);
  EXPECT_DOUBLE_EQ(j["length_m"].get<double>(), plan.route.length_m);
  std::remove(file.c_str());
  EXPECT_THROW(writeRouteJson("/nonexistent-dir/route.json", plan, vehicle()), std::runtime_error);
}

TEST(RouteValidator, ReportsTheFirstSegmentANewObstacleBlocks) {
  // An empty hall, scanned once; the route runs round it at mid height.
  const synthetic::World hall{{0, 0, 0}, {12, 6, 4}, {}};
  mapping::OccupancyMap local = synthetic::scanWorld(hall, {{3, 3, 2}, {9, 3, 2}}, 4000, 0.25);
  mapping::CollisionModel model(local, vehicle(), mapping::UnknownPolicy::Pessimistic);
  const FlightLimits lim;
  Route route = startRoute({2, 2, 2}, 0.0);
  appendLeg(route, {{2, 2, 2}, {10, 2, 2}}, 0.0, 1, lim);
  appendLeg(route, {{10, 2, 2}, {10, 4, 2}, {2, 4, 2}}, M_PI, 2, lim);
  const RouteValidator validator(model, 0.1);
  ASSERT_FALSE(validator.firstBlocked(route).has_value());
  // Something appears across the third segment (10,4) -> (2,4), beyond the segments before.
  int segment = -1;
  for (std::size_t i = 1; i < route.waypoints.size(); ++i) {
    if (route.waypoints[i].position == Eigen::Vector3d(2, 4, 2)) segment = int(i) - 1;
  }
  ASSERT_GE(segment, 2);
  mapping::Scan scan;
  scan.origin = {4, 5.5, 2};
  scan.hits = {{4, 4, 2}};
  local.insertScan(scan);
  model.sync();
  const auto blocked = validator.firstBlocked(route);
  ASSERT_TRUE(blocked.has_value());
  EXPECT_EQ(blocked->segment, segment);
  EXPECT_DOUBLE_EQ(blocked->t, route.waypoints[segment].t);
  // Past the obstacle on that segment: nothing ahead is blocked.
  const auto& a = route.waypoints[segment];
  const auto& b = route.waypoints[segment + 1];
  const double t_late = a.t + 0.95 * (b.t - a.t);
  EXPECT_FALSE(validator.firstBlocked(route, t_late, sampleRoute(route, t_late, lim).position));
  // Before it: blocked.
  EXPECT_TRUE(validator.firstBlocked(route, a.t + 0.1, sampleRoute(route, a.t + 0.1, lim).position));
}
