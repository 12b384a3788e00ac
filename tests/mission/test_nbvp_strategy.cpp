// The receding-horizon baseline, its view gain, and the particle strategy's frontier goals on
// hand-made maps: a corridor known free and walled, whose far end is open (the unknown lies
// beyond the gain range of any node near the vehicle) or sealed.
#include <gtest/gtest.h>

#include <algorithm>

#include "mapping/collision_model.hpp"
#include "mapping/fused_cloud.hpp"
#include "mapping/occupancy_map.hpp"
#include "mission/strategies.hpp"
#include "mission/unknown_in_view.hpp"

namespace {

using Eigen::Vector3d;

constexpr double kLength = 40.0;  // the corridor runs along x over [0, kLength]; 4 m square
/// The region explored in these tests: the corridor and 10 m beyond its open end.
const Eigen::AlignedBox3d kBox(Vector3d(-1, -4, -1), Vector3d(kLength + 10, 4, 6));

/// Cells of the box [lo, hi] at the map's 0.25 m resolution, as their centres.
std::vector<Vector3d> cellCentres(const Vector3d& lo, const Vector3d& hi) {
  std::vector<Vector3d> out;
  for (double x = lo.x() + 0.125; x < hi.x(); x += 0.25) {
    for (double y = lo.y() + 0.125; y < hi.y(); y += 0.25) {
      for (double z = lo.z() + 0.125; z < hi.z(); z += 0.25) out.emplace_back(x, y, z);
    }
  }
  return out;
}

/// Walls two cells thick on every side (so that no gain ray steps over one) and the inside
/// cleared by scans from points along the axis, their beams ending in the walls' inner layer
/// (a beam clears the cells before its end); the far end open unless `sealed`.
mapping::OccupancyMap corridor(bool sealed) {
  mapping::OccupancyMap map;
  const double end = kLength + (sealed ? 0.5 : 0.0);
  for (const auto& [lo, hi] : {std::pair{Vector3d(-0.5, -2.5, -0.5), Vector3d(end, -2.0, 4.5)},
                               {Vector3d(-0.5, 2.0, -0.5), Vector3d(end, 2.5, 4.5)},
                               {Vector3d(-0.5, -2.0, -0.5), Vector3d(end, 2.0, 0.0)},
                               {Vector3d(-0.5, -2.0, 4.0), Vector3d(end, 2.0, 4.5)},
                               {Vector3d(-0.5, -2.0, 0.0), Vector3d(0.0, 2.0, 4.0)}}) {
    map.insertOccupiedOnly(cellCentres(lo, hi));
  }
  if (sealed) map.insertOccupiedOnly(cellCentres(Vector3d(kLength, -2, 0), Vector3d(end, 2, 4)));
  for (double x = 0.5; x < kLength; x += 1.0) {
    mapping::Scan scan;
    scan.origin = Vector3d(x, 0, 2);
    scan.misses = cellCentres(Vector3d(std::max(x - 1, -0.25), -2.25, -0.25),
                              Vector3d(std::min(x + 1, kLength + 0.25), 2.25, 4.25));
    map.insertScan(scan);
  }
  return map;
}

/// A strategy's rounds in `map`, the vehicle hovering at the corridor's closed end.
class Rounds {
 public:
  Rounds(const mapping::OccupancyMap& map, const std::string& planner, config::MissionConfig config)
      : config_(withBox(std::move(config))),
        collision_(map, config_.vehicle, mapping::UnknownPolicy::Pessimistic),
        frontiers_(map, kBox, config_.frontier.frontiers),
        state_{map, collision_, cloud_, kBox, frontiers_},
        strategy_(mission::makeStrategy(planner, config_, kBox)) {}

  mission::StrategyPlan next() { return strategy_->plan(state_, mission::VehicleState{Vector3d(2, 0, 2), 0.0, 0.0}); }
  mission::ExplorationStrategy& strategy() { return *strategy_; }

 private:
  static config::MissionConfig withBox(config::MissionConfig c) {
    c.planning.box_min = kBox.min();
    c.planning.box_max = kBox.max();
    return c;
  }

  config::MissionConfig config_;
  mapping::CollisionModel collision_;
  mapping::FusedCloud cloud_;
  mapping::FrontierTracker frontiers_;
  mission::MapState state_;
  std::unique_ptr<mission::ExplorationStrategy> strategy_;
};

/// The particle planner on the CPU with a few particles for `steps` steps, no time budget and
/// no frontier fallback: its goals are its NBVs and frontier goals alone.
config::MissionConfig particlesOnly(int steps) {
  config::MissionConfig config;
  config.particle.backend = nbv::Backend::Cpu;
  config.particle.frontier_fallback = false;
  config.particle.simulation.particle_count = 256;
  config.particle.simulation.max_steps = steps;
  config.particle.simulation.max_time_ms = 0.0;
  return config;
}

/// One round of `planner` in `map`.
mission::StrategyPlan planIn(const mapping::OccupancyMap& map, const std::string& planner = "nbvp",
                             config::MissionConfig config = {}) {
  return Rounds(map, planner, std::move(config)).next();
}

TEST(UnknownInView, CountsTheUnknownCellsInSightOnly) {
  const mapping::OccupancyMap map = corridor(false);
  const mission::UnknownInView gain(128, 10.0, kBox);
  EXPECT_EQ(gain.count(map, Vector3d(2, 0, 2)), 0.0) << "walled in and known for 10 m around";
  // Near the open end the rays along the corridor leave it; those that meet a wall stop there.
  const double at_end = gain.count(map, Vector3d(kLength - 2, 0, 2));
  EXPECT_GT(at_end, 100.0);
  EXPECT_LT(at_end, mission::UnknownInView(128, 30.0, kBox).count(map, Vector3d(kLength - 2, 0, 2)));
  EXPECT_EQ(gain.count(corridor(true), Vector3d(kLength - 2, 0, 2)), 0.0) << "sealed: nothing left";
  // The unknown beyond the explored box is not counted: where the box ends with the
  // corridor, its open end shows nothing.
  const Eigen::AlignedBox3d ending(kBox.min(), Vector3d(kLength, 4, 6));
  EXPECT_EQ(mission::UnknownInView(128, 10.0, ending).count(map, Vector3d(kLength - 2, 0, 2)), 0.0);
  // Without a roof, the unknown above is most of what a view shows; rays below the horizontal
  // see only the few cells the scan's beams ended in without clearing.
  mapping::OccupancyMap roofless;
  roofless.insertOccupiedOnly(cellCentres(Vector3d(-11, -11, -0.5), Vector3d(11, 11, 0)));
  mapping::Scan scan;
  scan.origin = Vector3d(0, 0, 1.5);
  scan.misses = cellCentres(Vector3d(-11, -11, 0), Vector3d(11, 11, 2.25));
  roofless.insertScan(scan);
  const Eigen::AlignedBox3d open_air(Vector3d(-20, -20, -1), Vector3d(20, 20, 20));
  const double whole_sphere = mission::UnknownInView(128, 10.0, open_air).count(roofless, Vector3d(0, 0, 1.5));
  EXPECT_GT(whole_sphere, 500.0);
  EXPECT_LT(mission::UnknownInView(128, 10.0, open_air, -1.0).count(roofless, Vector3d(0, 0, 1.5)),
            0.1 * whole_sphere);
}

TEST(Nbvp, LeadsOnToUnknownBeyondTheGainRangeOfItsSurroundings) {
  const mapping::OccupancyMap map = corridor(false);
  ASSERT_EQ(map.occupancy(Vector3d(20, 0, 2)), mapping::Occupancy::Free);
  ASSERT_EQ(map.occupancy(Vector3d(20, 2.1, 2)), mapping::Occupancy::Occupied);
  ASSERT_EQ(map.occupancy(Vector3d(kLength + 2, 0, 2)), mapping::Occupancy::Unknown);
  // Everything within 10 m of the vehicle is known: the gain is 25 m down the corridor.
  const mission::StrategyPlan plan = planIn(map);
  ASSERT_GE(plan.route.waypoints.size(), 2u) << plan.note;
  EXPECT_GT(plan.route.waypoints.back().position.x(), 2.5) << "the first edge heads down the corridor";
  EXPECT_GT(plan.best_gain, 0.0);
}

TEST(Nbvp, EndsWithAReasonWhenTheGrownTreeSeesNothingUnknown) {
  const mission::StrategyPlan plan = planIn(corridor(true));
  EXPECT_LT(plan.route.waypoints.size(), 2u);
  EXPECT_NE(plan.note.find("no node of a 200-node tree"), std::string::npos) << plan.note;
}

TEST(ParticleStrategy, FrontierGoalsLeadWhereTheCloudHasNoGap) {
  // No points, so no particle finds a gap; the unknown beyond the open end is what is left.
  config::MissionConfig config = particlesOnly(200);
  config.particle.frontier_goals = 0;
  const mapping::OccupancyMap map = corridor(false);
  const mission::StrategyPlan particles_alone = planIn(map, "particle", config);
  EXPECT_LT(particles_alone.route.waypoints.size(), 2u) << particles_alone.note;

  config.particle.frontier_goals = 12;
  const mission::StrategyPlan with_frontiers = planIn(map, "particle", config);
  ASSERT_GE(with_frontiers.route.waypoints.size(), 2u) << with_frontiers.note;
  EXPECT_EQ(with_frontiers.goal, "frontier");
  EXPECT_GT(with_frontiers.route.waypoints.back().position.x(), kLength - 10) << "to the open end";
  EXPECT_LT(planIn(corridor(true), "particle", config).route.waypoints.size(), 2u) << "sealed: no frontier";
}

// The open end's frontier goal is seen from its standoff back down the corridor: out on the
// free side of the face's cells (which lie in its last 0.25 m), turned a little towards the
// axis where the cell lies beside a wall. Without one, from as near the face as the vehicle's
// clearance allows.
TEST(ParticleStrategy, SeesAFrontierGoalFromItsStandoff) {
  config::MissionConfig config = particlesOnly(200);
  config.particle.frontier_goal_spacing_m = 16.0;  // the face's corner cells nearest the cubes' centres
  const mapping::OccupancyMap map = corridor(false);
  for (const double standoff : {0.0, 3.0, 6.0}) {
    config.particle.frontier_goal_standoff_m = standoff;
    const mission::StrategyPlan plan = planIn(map, "particle", config);
    ASSERT_GE(plan.route.waypoints.size(), 2u) << plan.note;
    ASSERT_EQ(plan.goal, "frontier");
    const double x = plan.route.waypoints.back().position.x();
    if (standoff > 0.0) {
      EXPECT_LT(x, kLength - 0.125 - 0.8 * standoff) << standoff;
      EXPECT_GT(x, kLength - 0.125 - standoff - 0.3) << standoff;
    } else {
      EXPECT_GT(x, kLength - 1.0);
    }
  }
}

// A frontier cell flown to is passed over with the space within visited_gap_radius_m of it,
// and its cube offers its next cell nearest the centre instead. The open end's face spans two
// 16 m cubes (y below and above 0), 4 m high: were a cube's nearest cell all it offered, the
// goals would run out after two rounds.
TEST(ParticleStrategy, FrontierCubesOfferTheirNextCellOnceOneWasFlownTo) {
  config::MissionConfig config = particlesOnly(50);
  config.particle.frontier_goal_spacing_m = 16.0;
  const mapping::OccupancyMap map = corridor(false);  // Rounds keeps a reference
  Rounds rounds(map, "particle", config);
  std::vector<Vector3d> goals;
  for (int k = 0; k < 4; ++k) {
    const mission::StrategyPlan plan = rounds.next();
    ASSERT_EQ(plan.goal, "frontier") << "round " << k + 1 << ": " << plan.note;
    const Vector3d goal = plan.route.waypoints.back().position;
    for (const Vector3d& before : goals) EXPECT_GT((goal - before).norm(), 0.5) << "round " << k + 1;
    goals.push_back(goal);
  }
}

// The open end's face is the only frontier. Its cells lie within 3 m of each other, so with a
// goal radius of 1 m the strategy has several goals to fly to there, and with 4 m one.
TEST(FrontierStrategy, DoesNotFlyToTheSameFrontierCellTwice) {
  const mapping::OccupancyMap map = corridor(false);
  const auto goalCell = [](const mission::StrategyPlan& plan) -> Vector3d {
    EXPECT_EQ(plan.goal, "frontier") << plan.note;
    if (plan.viewpoints.empty()) return Vector3d::Constant(-100.0);
    return plan.viewpoints.front().gap.cast<double>();
  };
  config::MissionConfig config;
  config.frontier.goal_radius_m = 1.0;
  config.frontier.max_visits = 0;
  Rounds memoryless(map, "frontier", config);
  const Vector3d first = goalCell(memoryless.next());
  EXPECT_GT(first.x(), kLength - 1.0) << "a cell of the open end";
  EXPECT_EQ(goalCell(memoryless.next()), first) << "Yamauchi's rule alone picks the same nearest cell";

  config.frontier.max_visits = 1;
  Rounds remembering(map, "frontier", config);
  EXPECT_EQ(goalCell(remembering.next()), first);
  const Vector3d second = goalCell(remembering.next());
  EXPECT_GE((second - first).norm(), 1.0) << "a cell away from the one flown to";
  EXPECT_GT(second.x(), kLength - 1.0);
  remembering.strategy().forgetLatestPlan();  // the route to `second` was not flown
  EXPECT_EQ(goalCell(remembering.next()), second);

  config.frontier.max_visits = 2;
  Rounds twice(map, "frontier", config);
  EXPECT_EQ(goalCell(twice.next()), first);
  EXPECT_EQ(goalCell(twice.next()), first);
  EXPECT_EQ(goalCell(twice.next()), second);

  config.frontier.goal_radius_m = 4.0;
  config.frontier.max_visits = 1;
  Rounds wide(map, "frontier", config);
  goalCell(wide.next());
  const mission::StrategyPlan after = wide.next();
  EXPECT_LT(after.route.waypoints.size(), 2u);
  EXPECT_EQ(after.note, "every frontier cell lies near cells flown to before");
}

}  // namespace
