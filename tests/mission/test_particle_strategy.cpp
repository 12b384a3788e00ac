// The particle strategy's receding horizon on a ground plane with one hole: it flies to the
// hole's NBV and no further, and does not send the vehicle back to a gap it has flown to
// (unless the loop did not fly that plan), nor to one whose view shows too little unknown.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "mapping/collision_model.hpp"
#include "mapping/fused_cloud.hpp"
#include "mapping/occupancy_map.hpp"
#include "mission/strategies.hpp"
#include "mission/unknown_in_view.hpp"
#include "planning/route_planner.hpp"

namespace {

using Eigen::Vector3d;

/// A 16 x 16 m ground at z = 1 on a lattice of `spacing`, with a 2 x 2 m hole at (8, 8).
std::vector<Eigen::Vector3f> groundWithHole(float spacing) {
  std::vector<Eigen::Vector3f> points;
  for (float y = spacing / 2; y < 16.f; y += spacing) {
    for (float x = spacing / 2; x < 16.f; x += spacing) {
      if (std::abs(x - 8.f) >= 1.f || std::abs(y - 8.f) >= 1.f) points.emplace_back(x, y, 1.f);
    }
  }
  return points;
}

config::MissionConfig config() {
  config::MissionConfig c;
  c.particle.backend = nbv::Backend::Cpu;
  c.particle.frontier_fallback = false;  // what the particles alone decide
  c.particle.simulation.particle_count = 2048;
  c.particle.simulation.max_steps = 2000;
  c.particle.simulation.max_time_ms = 0.0;  // deterministic: steps, not wall time, end a round
  c.particle.simulation.merge_radius = 3.0f;
  // Every round simulates (not only the late phase): these tests are of what a round's
  // particles give; the late phase has its own below.
  c.particle.simulate_below_unknown = 0.0;
  return c;
}

/// The ground with its hole in the map and the cloud, and the vehicle above a corner.
class HoleInTheGround : public ::testing::Test {
 protected:
  HoleInTheGround() {
    c.planning.box_min = box.min();
    c.planning.box_max = box.max();
    const std::vector<Eigen::Vector3f> ground = groundWithHole(nbv::colliderMinDistance(c.particle.simulation));
    map.insertOccupiedOnly(ground);
    cloud.insert(ground);
  }

  /// Free space scanned from `origin` over the box [lo, hi] on a half-metre lattice, so that
  /// the map has frontiers.
  void scanFreeSpace(const Vector3d& origin, const Vector3d& lo, const Vector3d& hi) {
    mapping::Scan scan;
    scan.origin = origin;
    for (double x = lo.x(); x <= hi.x(); x += 0.5)
      for (double y = lo.y(); y <= hi.y(); y += 0.5)
        for (double z = lo.z(); z <= hi.z(); z += 0.5) scan.misses.emplace_back(x, y, z);
    map.insertScan(scan);
    collision.sync();
    frontiers.update(map);
  }

  /// A new strategy of `c`, its particles given every collider of the ground (the cloud
  /// hands a new strategy only the points it has not handed out yet).
  void restart() {
    particle = mission::makeStrategy("particle", c, box);
    cloud = mapping::FusedCloud();
    cloud.insert(groundWithHole(nbv::colliderMinDistance(c.particle.simulation)));
  }

  const Eigen::AlignedBox3d box{Vector3d(0, 0, 0), Vector3d(16, 16, 10)};
  config::MissionConfig c = config();
  mapping::OccupancyMap map;
  mapping::FusedCloud cloud;
  // Unknown space counts as free so that routes exist in a map that knows only the ground.
  mapping::CollisionModel collision{map, c.vehicle, mapping::UnknownPolicy::Optimistic};
  mapping::FrontierTracker frontiers{map, box, c.frontier.frontiers};
  mission::MapState state{map, collision, cloud, box, frontiers};
  std::unique_ptr<mission::ExplorationStrategy> particle = mission::makeStrategy("particle", c, box);
  const mission::VehicleState vehicle{Vector3d(3, 3, 6), 0.0, 0.0};
};

TEST_F(HoleInTheGround, FliesToTheFirstNbvAndNotBackToAGapItFlewTo) {
  const mission::StrategyPlan first = particle->plan(state, vehicle);
  ASSERT_GE(first.route.waypoints.size(), 2u) << first.note;
  ASSERT_FALSE(first.viewpoints.empty());
  EXPECT_LT((first.viewpoints.front().gap.head<2>() - Eigen::Vector2f(8, 8)).norm(), 1.5f) << "the hole";
  int nbvs = 0;
  for (const planning::Waypoint& w : first.route.waypoints) nbvs += w.nbv_rank ? 1 : 0;
  EXPECT_EQ(nbvs, 1) << "route_nbvs = 1: the route ends at its first NBV";
  EXPECT_TRUE(first.route.waypoints.back().nbv_rank.has_value());

  // The same map again: the particles find the same hole, which has been flown to.
  const mission::StrategyPlan second = particle->plan(state, vehicle);
  ASSERT_FALSE(second.viewpoints.empty());
  EXPECT_LT((second.viewpoints.front().gap - first.viewpoints.front().gap).norm(), c.particle.visited_gap_radius_m);
  EXPECT_LT(second.route.waypoints.size(), 2u) << second.note;
  EXPECT_NE(second.note.find("no NBV worth flying to"), std::string::npos) << second.note;
}

// A plan the loop did not fly (the route before it was cut short) leaves no memory: its gap
// is flown to by the next plan.
TEST_F(HoleInTheGround, AForgottenPlanLeavesItsGapToFlyTo) {
  // The particles kept from the first round pass the hole less often in the second: any gain
  // is worth flying to here, so that only the memory of flown gaps decides.
  c.mission.min_gain_threshold = 1.0;
  particle = mission::makeStrategy("particle", c, box);
  const mission::StrategyPlan first = particle->plan(state, vehicle);
  ASSERT_GE(first.route.waypoints.size(), 2u) << first.note;
  particle->forgetLatestPlan();
  const mission::StrategyPlan again = particle->plan(state, vehicle);
  ASSERT_GE(again.route.waypoints.size(), 2u) << again.note;
  EXPECT_LT((again.route.waypoints.back().position - first.route.waypoints.back().position).norm(), 1.0);
}

// A vehicle shut in a closed room finds no path to the hole's NBV: the gap rests for
// unreachable_rest_rounds rounds (no route is planned to it), then it is tried again.
TEST_F(HoleInTheGround, AGapWithNoPathRestsThenIsTriedAgain) {
  std::vector<Eigen::Vector3f> walls;
  const Eigen::Vector3f lo(1, 1, 4), hi(5, 5, 8);
  for (float x = lo.x(); x <= hi.x(); x += 0.2f)
    for (float y = lo.y(); y <= hi.y(); y += 0.2f)
      for (float z = lo.z(); z <= hi.z(); z += 0.2f) {
        const Eigen::Vector3f p(x, y, z);
        const bool face = (p - lo).cwiseAbs().minCoeff() < 0.1f || (p - hi).cwiseAbs().minCoeff() < 0.1f;
        if (face) walls.push_back(p);
      }
  map.insertOccupiedOnly(walls);  // in the map only: the particles see the ground alone
  collision.sync();
  c.mission.min_gain_threshold = 1.0;
  c.particle.unreachable_rest_rounds = 1;
  particle = mission::makeStrategy("particle", c, box);
  const auto routed = [](const mission::StrategyPlan& p) { return p.compute_ms.count("route order") == 1; };

  const mission::StrategyPlan first = particle->plan(state, vehicle);
  EXPECT_TRUE(routed(first)) << first.note;
  EXPECT_LT(first.route.waypoints.size(), 2u) << "no way out of the room";
  const mission::StrategyPlan second = particle->plan(state, vehicle);
  EXPECT_FALSE(routed(second)) << second.note;
  EXPECT_NE(second.note.find("found unreachable"), std::string::npos) << second.note;
  const mission::StrategyPlan third = particle->plan(state, vehicle);
  EXPECT_TRUE(routed(third)) << "the rest is over: " << third.note;
}

// An NBV whose view shows fewer than min_unknown_in_view unknown cells is not flown to (the
// particles still pass a gap whose ground the scanner has seen all it can of); one that shows
// that many is.
TEST_F(HoleInTheGround, AViewShowingTooLittleUnknownIsNotFlownTo) {
  c.particle.frontier_goals = 0;  // the hole's NBV alone
  const auto planWithThreshold = [&](double min_unknown) {
    c.particle.min_unknown_in_view = min_unknown;
    restart();
    return particle->plan(state, vehicle);
  };
  const mission::StrategyPlan flown = planWithThreshold(0.0);
  ASSERT_GE(flown.route.waypoints.size(), 2u) << flown.note;
  const mission::UnknownInView unknown(c.particle.view_gain_rays, c.particle.view_gain_range_m, box,
                                       c.particle.view_gain_max_elevation_deg);
  const int rank = flown.route.waypoints.back().nbv_rank.value_or(0);
  const auto goal = std::find_if(flown.viewpoints.begin(), flown.viewpoints.end(),
                                 [&](const nbv::Viewpoint& v) { return v.rank == rank; });
  ASSERT_NE(goal, flown.viewpoints.end()) << "the route ends at an NBV";
  const double shown = unknown.count(map, goal->view_position.cast<double>());
  ASSERT_GT(shown, 0.0);

  // Margins of a factor 2: another round's particles may pick a neighbouring cell of the hole.
  const mission::StrategyPlan enough = planWithThreshold(shown / 2);
  EXPECT_GE(enough.route.waypoints.size(), 2u) << enough.note;
  const mission::StrategyPlan too_little = planWithThreshold(2 * shown);
  EXPECT_LT(too_little.route.waypoints.size(), 2u) << too_little.note;
  EXPECT_NE(too_little.note.find("unknown in view"), std::string::npos) << too_little.note;
}

// The ablation switch (particle.nbv_goals: false): the simulation does not run, so no round
// has an NBV, a colliders or a simulation stage, and what the round flies to is a frontier
// goal; with frontier_goals 0 too, the frontier fallback's. Run beside it, the default's
// round on the same map simulates and finds the hole.
TEST_F(HoleInTheGround, WithoutNbvGoalsNoSimulationRunsAndFrontiersAreFlown) {
  scanFreeSpace(vehicle.position, Vector3d(1, 1, 3), Vector3d(6, 6, 8));  // around the vehicle
  const auto planWith = [&](bool nbv_goals, int frontier_goals) {
    c.particle.nbv_goals = nbv_goals;
    c.particle.frontier_goals = frontier_goals;
    c.particle.frontier_fallback = true;
    restart();
    return particle->plan(state, vehicle);
  };
  const mission::StrategyPlan with_nbvs = planWith(true, 24);
  EXPECT_EQ(with_nbvs.compute_ms.count("nbv"), 1u);
  ASSERT_FALSE(with_nbvs.viewpoints.empty()) << with_nbvs.note;
  EXPECT_LT((with_nbvs.viewpoints.front().gap.head<2>() - Eigen::Vector2f(8, 8)).norm(), 1.5f) << "the hole";

  for (const int frontier_goals : {24, 0}) {
    const mission::StrategyPlan off = planWith(false, frontier_goals);
    EXPECT_NE(particle->backend().find("none"), std::string::npos) << particle->backend();
    ASSERT_GE(off.route.waypoints.size(), 2u) << off.note;
    EXPECT_EQ(off.goal, "frontier") << off.note;
    for (const char* stage : {"nbv", "colliders"}) EXPECT_EQ(off.compute_ms.count(stage), 0u) << stage;
    EXPECT_EQ(off.best_gain, 0.0) << "no particle gain";
    EXPECT_TRUE(off.viewpoints.empty()) << "no particle NBVs";
    const bool fell_back = off.note.find("no NBV worth flying to: frontier cell") != std::string::npos;
    EXPECT_EQ(fell_back, frontier_goals == 0) << off.note;
    EXPECT_FALSE(cloud.takeNewColliderPoints().empty()) << "no simulation took the colliders";
  }
}

// particle.gap_weight: the particles weigh the goals by the share of their gain through gaps
// each goal's view sees. The NBVs themselves are not flown to here (min_gain_threshold above
// any gain), so that the frontier goals of a corridor scanned far from the hole compete
// alone: without the weight the route's first goal is one near the vehicle, out of the
// hole's range; weighed, it is one whose view sees the hole. With gap_weight_max_unknown
// below what the frontier goals see, the round is not weighed.
TEST_F(HoleInTheGround, GapWeightDrawsTheRouteToAGoalThatSeesTheGap) {
  scanFreeSpace(Vector3d(2, 2, 6), Vector3d(0.5, 0.5, 4), Vector3d(15.5, 3, 8));  // a corridor along y = 0
  const mission::VehicleState start{Vector3d(2, 2, 6), 0.0, 0.0};
  const Vector3d hole(8, 8, 1);
  c.particle.view_gain_range_m = 7.0;  // the corridor's near end is out of the hole's range
  c.particle.frontier_goal_spacing_m = 2.0;  // goals all along the corridor
  c.particle.frontier_goals = 12;
  c.particle.simulation.max_steps = 800;
  const auto planWith = [&](double weight, double max_unknown) {
    c.mission.min_gain_threshold = 1e9;  // no NBV is a goal; the particles only weigh
    c.particle.gap_weight = weight;
    c.particle.gap_weight_max_unknown = max_unknown;
    restart();
    return particle->plan(state, start);
  };
  const auto seesHole = [&](const mission::StrategyPlan& p) {
    const Vector3d end = p.route.waypoints.back().position;
    return (end - hole).norm() < c.particle.view_gain_range_m && planning::seesGap(map, end, hole);
  };

  const mission::StrategyPlan plain = planWith(0.0, 0.0);
  ASSERT_GE(plain.route.waypoints.size(), 2u) << plain.note;
  EXPECT_EQ(plain.goal, "frontier") << plain.note;
  EXPECT_FALSE(seesHole(plain)) << "ends at " << plain.route.waypoints.back().position.transpose();
  EXPECT_EQ(plain.note.find("weighed by the gaps"), std::string::npos) << plain.note;

  const mission::StrategyPlan weighed = planWith(1000.0, 0.0);
  ASSERT_FALSE(weighed.viewpoints.empty()) << weighed.note;
  ASSERT_LT((weighed.viewpoints.front().gap.head<2>() - Eigen::Vector2f(8, 8)).norm(), 1.5f) << "the hole";
  ASSERT_GE(weighed.route.waypoints.size(), 2u) << weighed.note;
  EXPECT_EQ(weighed.goal, "frontier") << weighed.note;
  EXPECT_TRUE(seesHole(weighed)) << "ends at " << weighed.route.waypoints.back().position.transpose();
  EXPECT_NE(weighed.note.find("weighed by the gaps"), std::string::npos) << weighed.note;

  const mission::StrategyPlan early = planWith(1000.0, 1.0);  // every frontier goal sees more than 1 cell
  EXPECT_EQ(early.note.find("weighed by the gaps"), std::string::npos) << early.note;
  EXPECT_FALSE(seesHole(early)) << "ends at " << early.route.waypoints.back().position.transpose();
}

// particle.simulate_below_unknown: the simulation waits for the late phase. Over a corridor
// scanned far from the hole, whose frontier goals each see more than a cell, a limit of one
// cell keeps every round early: no colliders go to the particles' simulation, no simulation
// stage, no NBV. With a limit above anything a view sees, the first round (no frontier goals
// seen yet) flies the frontier goals alone and the second simulates and finds the hole.
TEST_F(HoleInTheGround, TheSimulationWaitsForTheLatePhase) {
  scanFreeSpace(Vector3d(2, 2, 6), Vector3d(0.5, 0.5, 4), Vector3d(15.5, 3, 8));  // a corridor along y = 0
  const mission::VehicleState start{Vector3d(2, 2, 6), 0.0, 0.0};
  c.particle.frontier_goals = 12;
  c.particle.frontier_goal_spacing_m = 2.0;
  c.particle.frontier_fallback = true;
  const auto twoRounds = [&](double limit) {
    c.particle.simulate_below_unknown = limit;
    restart();
    const mission::StrategyPlan first = particle->plan(state, start);
    return std::make_pair(first, particle->plan(state, start));
  };
  const auto simulated = [](const mission::StrategyPlan& p) { return p.compute_ms.count("nbv") == 1; };

  const auto [early1, early2] = twoRounds(1.0);
  for (const mission::StrategyPlan* p : {&early1, &early2}) {
    EXPECT_FALSE(simulated(*p)) << p->note;
    EXPECT_EQ(p->compute_ms.count("colliders"), 0u) << "the colliders wait in the cloud";
    EXPECT_TRUE(p->viewpoints.empty()) << p->note;
    EXPECT_NE(p->note.find("early phase"), std::string::npos) << p->note;
    ASSERT_GE(p->route.waypoints.size(), 2u) << p->note;
    EXPECT_EQ(p->goal, "frontier") << p->note;
  }

  EXPECT_FALSE(cloud.takeNewColliderPoints().empty()) << "no early round took the colliders";

  const auto [first, late] = twoRounds(1e9);
  EXPECT_FALSE(simulated(first)) << "the first round has no frontier goals to go by: " << first.note;
  EXPECT_TRUE(simulated(late)) << late.note;
  ASSERT_FALSE(late.viewpoints.empty()) << late.note;
  EXPECT_LT((late.viewpoints.front().gap.head<2>() - Eigen::Vector2f(8, 8)).norm(), 1.5f) << "the hole";
}

// particle.pour_margin_m: late rounds pour the particles over the previous round's frontier
// goals (the corridor along y = 0-3) widened by the margin, at the box's density. A margin that
// reaches the hole (y = 7-9) finds it with fewer particles than the box's; one that stops
// short of it finds no gap there: the particles fell only where the frontier is.
TEST_F(HoleInTheGround, TheParticlesPourOverTheFrontiersRemnants) {
  scanFreeSpace(Vector3d(2, 2, 6), Vector3d(0.5, 0.5, 4), Vector3d(15.5, 3, 8));
  const mission::VehicleState start{Vector3d(2, 2, 6), 0.0, 0.0};
  c.particle.frontier_goals = 12;
  c.particle.frontier_goal_spacing_m = 2.0;
  c.particle.frontier_fallback = true;
  c.particle.simulate_below_unknown = 1e9;  // the second round simulates
  c.particle.pour_min_particles = 256;
  const auto secondRound = [&](double margin) {
    c.particle.pour_margin_m = margin;
    restart();
    particle->plan(state, start);
    return particle->plan(state, start);
  };
  const auto nearHole = [](const nbv::Viewpoint& v) { return (v.gap.head<2>() - Eigen::Vector2f(8, 8)).norm() < 1.5f; };

  const mission::StrategyPlan wide = secondRound(6.0);
  ASSERT_EQ(wide.compute_ms.count("nbv"), 1u) << wide.note;
  ASSERT_FALSE(wide.viewpoints.empty()) << wide.note;
  EXPECT_TRUE(nearHole(wide.viewpoints.front())) << wide.viewpoints.front().gap.transpose();
  const std::size_t at = wide.note.find(" particles over ");
  ASSERT_NE(at, std::string::npos) << wide.note;
  const std::size_t count_at = wide.note.rfind(' ', at - 1) + 1;
  const int poured = std::stoi(wide.note.substr(count_at, at - count_at));
  EXPECT_LT(poured, static_cast<int>(c.particle.simulation.particle_count)) << wide.note;
  EXPECT_GE(poured, 256) << wide.note;

  const mission::StrategyPlan narrow = secondRound(1.0);
  ASSERT_EQ(narrow.compute_ms.count("nbv"), 1u) << narrow.note;
  EXPECT_TRUE(std::none_of(narrow.viewpoints.begin(), narrow.viewpoints.end(), nearHole)) << narrow.note;
  for (const nbv::Viewpoint& v : narrow.viewpoints) EXPECT_LT(v.gap.y(), 3.5f + 1.0f + 0.5f) << v.gap.transpose();
}

// particle.nbv_view: the generator's view stands view_lift_m above the hole; beside, the hole
// is viewed as a frontier cell is, from the free position nearest frontier_goal_standoff_m
// out on its free side, which sees it; the route flies there and faces the hole.
TEST_F(HoleInTheGround, BesideViewsStandAtTheGapsFreeSideFacingIt) {
  scanFreeSpace(vehicle.position, Vector3d(0.5, 0.5, 1.5), Vector3d(15.5, 15.5, 8));  // all above the ground
  c.particle.frontier_goals = 0;
  c.particle.min_unknown_in_view = 0.0;
  struct Flown {
    Vector3d gap, end;
    double yaw = 0.0;
  };
  const auto toFirstNbv = [&](config::NbvView view) {
    c.particle.nbv_view = view;
    restart();
    const mission::StrategyPlan p = particle->plan(state, vehicle);
    Flown f;
    if (p.viewpoints.empty() || p.route.waypoints.size() < 2) {
      ADD_FAILURE() << "no route to an NBV: " << p.note;
      return f;
    }
    const planning::Waypoint& end = p.route.waypoints.back();
    const auto goal = std::find_if(p.viewpoints.begin(), p.viewpoints.end(),
                                   [&](const nbv::Viewpoint& v) { return v.rank == end.nbv_rank.value_or(0); });
    EXPECT_NE(goal, p.viewpoints.end()) << "the route ends at an NBV: " << p.note;
    if (goal != p.viewpoints.end()) f.gap = goal->gap.cast<double>();
    f.end = end.position;
    f.yaw = end.yaw;
    return f;
  };
  const Flown above = toFirstNbv(config::NbvView::Above);
  EXPECT_NEAR(above.end.z() - above.gap.z(), c.particle.simulation.view_lift, c.planning.goal_search_radius_m);

  const Flown beside = toFirstNbv(config::NbvView::Beside);
  ASSERT_LT((beside.gap.head<2>() - Eigen::Vector2d(8, 8)).norm(), 1.5) << "the hole";
  EXPECT_LT((beside.end - beside.gap).norm(), c.particle.frontier_goal_standoff_m + c.planning.goal_search_radius_m + 0.5);
  EXPECT_LT(beside.end.z() - beside.gap.z(), above.end.z() - above.gap.z() - 0.5) << "lower than the lift";
  EXPECT_TRUE(planning::seesGap(map, beside.end, beside.gap)) << beside.end.transpose();
  EXPECT_NEAR(std::remainder(beside.yaw - planning::yawFacing(beside.end, beside.gap, beside.yaw), 2 * M_PI), 0.0, 0.05);
}

}  // namespace
