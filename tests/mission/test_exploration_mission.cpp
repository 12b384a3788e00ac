// The closed loop end to end in a small world: it explores, never touches the ground truth,
// ends for a stated reason and lands at home; each termination rule fires when it should.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "mission/exploration_mission.hpp"
#include "mission/explore_outputs.hpp"
#include "mission/flight.hpp"
#include "small_world.hpp"

namespace {

using Eigen::AlignedBox3d;
using Eigen::Vector3d;

using mission_test::groundAnd;
using mission_test::smallWorld;

config::MissionConfig smallConfig() {
  config::MissionConfig c = mission_test::lightConfig();  // 1 deg beams: a lighter sensor for a test
  c.mission.flight_time_budget_s = 150.0;
  c.mission.reserve_s = 10.0;
  c.mission.takeoff_altitude_m = 8.0;
  c.mission.max_rounds = 12;
  c.particle.backend = nbv::Backend::Cpu;
  c.particle.simulation.particle_count = 2048;
  c.particle.simulation.max_steps = 600;
  c.particle.simulation.max_time_ms = 0.0;  // steps, not wall time, end a round: the same flight on any machine
  c.particle.simulation.merge_radius = 3.0f;
  return c;
}

void expectSafeAndHome(const mission::MissionResult& r) {
  EXPECT_TRUE(r.collisions.empty());
  EXPECT_TRUE(r.landed_home) << r.termination;
  EXPECT_FALSE(r.termination.empty());
  EXPECT_GT(r.coverage.last().surface, 0.2) << r.termination;
  EXPECT_GE(r.flight_time_s, r.coverage.last().t);
  EXPECT_GT(r.path_length_m, 0.0);
}

class Planners : public ::testing::TestWithParam<const char*> {};

TEST_P(Planners, ExploresSafelyAndLandsHome) {
  config::MissionConfig c = smallConfig();
  // Every round simulates: the small world's rounds end before its frontier goals see fewer
  // than simulate_below_unknown cells (the late phase), and the NBVs are to be flown here.
  c.particle.simulate_below_unknown = 0.0;
  mission::ExplorationMission run(c, smallWorld(), GetParam());
  const mission::MissionResult r = run.run();
  expectSafeAndHome(r);
  EXPECT_GE(r.rounds, 1);
  const nlohmann::json summary = mission::summaryJson(r);
  for (const char* key : {"planner", "world", "seed", "coverage", "t50_s", "t80_s", "t95_s",
                          "flight_time_s", "path_length_m", "rounds", "compute_ms",
                          "upkeep_ms", "collisions", "termination"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  // Every batch of scans was fused, and the map and collision model kept up; the frontiers
  // only for the planners that read them.
  for (const char* part : {"map", "collision"}) EXPECT_GT(summary["upkeep_ms"].value(part, 0.0), 0.0) << part;
  if (std::string(GetParam()) == "nbvp") {
    EXPECT_FALSE(summary["upkeep_ms"].contains("frontiers"));
  } else {
    EXPECT_GT(summary["upkeep_ms"].value("frontiers", 0.0), 0.0);
  }
  EXPECT_EQ(summary["planner"], GetParam());
  // Every round is counted once by what its route flew to, and each planner's own goal
  // (particle: NBVs; the baselines: a frontier cell, a tree branch) is among them.
  int counted = 0;
  for (const auto& [goal, rounds] : r.rounds_by_goal) counted += rounds;
  EXPECT_EQ(counted, r.rounds);
  const std::map<std::string, std::string> own = {
      {"particle", "nbvs"}, {"fuel", "viewpoint"}, {"frontier", "frontier"}, {"nbvp", "branch"}};
  EXPECT_GE(summary["rounds_by_goal"].value(own.at(GetParam()), 0), 1) << summary["rounds_by_goal"];
}

INSTANTIATE_TEST_SUITE_P(All, Planners, ::testing::Values("particle", "fuel", "frontier", "nbvp"));

// The downward fan sees one line while the vehicle hovers: each strategy's routes end with its
// own turn in place (view_sweep_deg), appended by the loop, at the yaw rate.
TEST(ViewSweep, EachPlannersRoutesEndWithItsTurnInPlace) {
  config::MissionConfig c = smallConfig();
  c.mission.max_rounds = 3;
  c.particle.view_sweep_deg = 135.0;
  c.particle.view_sweep_on_arrival = false;
  c.frontier.view_sweep_deg = 270.0;
  c.nbvp.view_sweep_deg = 60.0;
  const std::map<std::string, double> sweep = {{"particle", 135.0}, {"frontier", 270.0}, {"nbvp", 60.0}};
  for (const auto& [planner, deg] : sweep) {
    const mission::MissionResult r = mission::ExplorationMission(c, smallWorld(), planner).run();
    const std::vector<planning::Waypoint>& w = r.last_route.waypoints;
    const std::size_t steps = static_cast<std::size_t>(std::ceil(deg / 90.0));
    ASSERT_GT(w.size(), steps + 1) << planner;
    const planning::Waypoint& arrival = w[w.size() - 1 - steps];
    double swept = 0.0;
    for (std::size_t i = w.size() - steps; i < w.size(); ++i) {
      EXPECT_NEAR((w[i].position - arrival.position).norm(), 0.0, 1e-12) << planner;
      swept += std::remainder(w[i].yaw - w[i - 1].yaw, 2 * M_PI);
    }
    EXPECT_NEAR(swept, deg * M_PI / 180.0, 1e-9) << planner;
    EXPECT_NEAR(w.back().t - arrival.t, deg * M_PI / 180.0 / c.planning.limits.yaw_rate, 1e-9) << planner;
  }
}

// The particle planner sweeps its turn as the route's last segment arrives (by default): the
// arrival's sweep and the turn in place after it, if any, add up to view_sweep_deg.
TEST(ViewSweep, TheParticlePlannerSweepsOnArrival) {
  config::MissionConfig c = smallConfig();
  c.mission.max_rounds = 3;
  c.particle.view_sweep_deg = 135.0;
  ASSERT_TRUE(c.particle.view_sweep_on_arrival);
  const mission::MissionResult r = mission::ExplorationMission(c, smallWorld(), "particle").run();
  const std::vector<planning::Waypoint>& w = r.last_route.waypoints;
  const auto arrival = std::find_if(w.rbegin(), w.rend(), [](const planning::Waypoint& p) { return p.sweep != 0.0; });
  ASSERT_NE(arrival, w.rend()) << "no waypoint sweeps on arrival";
  double swept = arrival->sweep;
  for (auto it = arrival.base(); it != w.end(); ++it) {
    EXPECT_NEAR((it->position - arrival->position).norm(), 0.0, 1e-12);
    swept += std::remainder(it->yaw - (it - 1)->yaw, 2 * M_PI);
  }
  EXPECT_NEAR(swept, 135.0 * M_PI / 180.0, 1e-9);
}

// Issue 7's integration test: the default mission (default sensor, particles, planner and
// battery) on the CPU backend covers 90 % of a small world, without a contact, and lands.
// Only what the world's size dictates differs: a climb of 8 m and a merge radius of 3 m.
TEST(DefaultMission, CoversNinetyPercentOfASmallWorldOnTheCpu) {
  config::MissionConfig c;
  c.particle.backend = nbv::Backend::Cpu;
  c.mission.takeoff_altitude_m = 8.0;
  c.mission.coverage_target = 0.9;
  c.particle.simulation.merge_radius = 3.0f;
  mission::ExplorationMission run(c, smallWorld(), "particle");
  const mission::MissionResult r = run.run();
  EXPECT_EQ(r.termination, "coverage target reached");
  EXPECT_GE(r.coverage.last().surface, 0.9);
  EXPECT_TRUE(r.collisions.empty());
  EXPECT_TRUE(r.landed_home);
}

double secondsOfRounds(const mission::MissionResult& r) {
  double s = 0.0;
  for (double ms : r.round_ms) s += ms / 1000.0;
  return s;
}

// Compute is charged to mission time, but rounds run while the vehicle flies: the next round
// is computed during the end of the route before it, and the vehicle waits only for what is
// left of it. With planning ahead off it hovers for every round in full.
TEST(RoundsAhead, TheVehicleWaitsOnlyForWhatARoundHasLeft) {
  config::MissionConfig c = smallConfig();
  c.loop.plan_ahead_factor = 0.0;
  const mission::MissionResult hovering = mission::ExplorationMission(c, smallWorld(), "particle").run();
  EXPECT_EQ(hovering.rounds_planned_ahead, 0);
  EXPECT_NEAR(hovering.time_s.at("waiting for rounds"), secondsOfRounds(hovering), 1e-6);

  c.loop.plan_ahead_factor = 1.5;
  const mission::MissionResult ahead = mission::ExplorationMission(c, smallWorld(), "particle").run();
  expectSafeAndHome(ahead);
  ASSERT_GE(ahead.rounds, 3);
  // Every round after the first that followed a whole route was computed on the way.
  EXPECT_GE(ahead.rounds_planned_ahead, ahead.rounds / 2) << ahead.rounds;
  EXPECT_LE(ahead.rounds_discarded, ahead.rounds_planned_ahead);
  const double waited = ahead.time_s.count("waiting for rounds") ? ahead.time_s.at("waiting for rounds") : 0.0;
  EXPECT_LT(waited, 0.5 * secondsOfRounds(ahead)) << secondsOfRounds(ahead);
  EXPECT_EQ(mission::summaryJson(ahead)["rounds_planned_ahead"], ahead.rounds_planned_ahead);
}

TEST(Termination, CoverageTargetEndsTheMission) {
  config::MissionConfig c = smallConfig();
  c.mission.coverage_target = 0.05;
  mission::ExplorationMission run(c, smallWorld(), "frontier");
  const mission::MissionResult r = run.run();
  EXPECT_EQ(r.termination, "coverage target reached");
  EXPECT_TRUE(r.landed_home);
}

TEST(Termination, RoundLimitEndsTheMission) {
  config::MissionConfig c = smallConfig();
  c.mission.max_rounds = 1;
  mission::ExplorationMission run(c, smallWorld(), "frontier");
  const mission::MissionResult r = run.run();
  EXPECT_EQ(r.rounds, 1);
  EXPECT_EQ(r.termination, "round limit");
}

TEST(Termination, BudgetEndsTheMissionWithTheReserveKept) {
  config::MissionConfig c = smallConfig();
  c.mission.flight_time_budget_s = 40.0;
  c.mission.reserve_s = 5.0;
  mission::ExplorationMission run(c, smallWorld(), "frontier");
  const mission::MissionResult r = run.run();
  EXPECT_EQ(r.termination, "flight-time budget");
  EXPECT_TRUE(r.landed_home);
  // Checked along the route, not only between rounds: the battery is never overdrawn.
  EXPECT_LE(r.flight_time_s, c.mission.flight_time_budget_s);
  // One battery: one sortie, ended by the budget, and no swap.
  ASSERT_EQ(r.sorties.size(), 1u);
  EXPECT_EQ(r.sorties[0].ended_by, "flight-time budget");
  EXPECT_EQ(r.time_s.count("battery swap"), 0u);
  EXPECT_EQ(mission::summaryJson(r)["battery_swaps"], 0);
}

// Battery swaps: when only the way home is left, the vehicle lands, waits the swap time on the
// ground, takes off again and goes on exploring, for every planner; the summary tells the
// sorties, and the two clocks (mission time with the swaps, flight time without) apart.
class Batteries : public ::testing::TestWithParam<const char*> {};

TEST_P(Batteries, ALandedVehicleSwapsItsBatteryTakesOffAgainAndGoesOnExploring) {
  config::MissionConfig c = smallConfig();
  c.mission.flight_time_budget_s = 40.0;
  c.mission.reserve_s = 5.0;
  c.mission.batteries = 3;
  c.mission.battery_swap_s = 30.0;
  c.mission.max_rounds = 40;
  c.loop.way_home_check_m = 5.0;  // the path home measured at every round, as far from home in a town
  mission::ExplorationMission run(c, smallWorld(), GetParam());
  const mission::MissionResult r = run.run();
  EXPECT_TRUE(r.collisions.empty());
  EXPECT_TRUE(r.landed_home) << r.termination;
  ASSERT_GE(r.sorties.size(), 2u) << r.termination;
  ASSERT_LE(r.sorties.size(), 3u);
  double air = 0.0;
  for (std::size_t k = 0; k < r.sorties.size(); ++k) {
    const mission::Sortie& s = r.sorties[k];
    EXPECT_FALSE(s.flying());
    EXPECT_LE(s.landing_t - s.takeoff_t, c.mission.flight_time_budget_s) << "sortie " << k;
    air += s.landing_t - s.takeoff_t;
    if (k + 1 == r.sorties.size()) break;
    EXPECT_EQ(s.ended_by, "flight-time budget");
    EXPECT_NEAR(r.sorties[k + 1].takeoff_t - s.landing_t, c.mission.battery_swap_s, 1e-9);
    // It went on exploring: more was seen by the next landing than by this one.
    EXPECT_GT(r.sorties[k + 1].surface_at_landing, s.surface_at_landing) << "sortie " << k + 2;
  }
  EXPECT_EQ(r.sorties.back().ended_by, r.termination);
  EXPECT_GT(r.upkeep_ms.count("way home"), 0u);
  // On the ground between sorties, where it took off: the swaps are not flown.
  for (const sim_world::Pose& p : r.trajectory) {
    for (std::size_t k = 0; k + 1 < r.sorties.size(); ++k) {
      if (p.t <= r.sorties[k].landing_t || p.t > r.sorties[k + 1].takeoff_t) continue;
      EXPECT_LT((p.position - r.trajectory.front().position).norm(), 1e-6) << "at " << p.t;
    }
  }
  const double swaps = double(r.sorties.size() - 1);
  EXPECT_NEAR(r.flight_time_s, air, 1e-6);
  EXPECT_NEAR(r.time_s.at("battery swap"), swaps * c.mission.battery_swap_s, 1e-9);
  for (const mission::CoverageSample& s : r.coverage.samples()) EXPECT_LE(s.flight_t, s.t + 1e-9);
  EXPECT_NEAR(r.coverage.last().t - r.coverage.last().flight_t, swaps * c.mission.battery_swap_s, 1e-6);

  const nlohmann::json summary = mission::summaryJson(r);
  EXPECT_EQ(summary["battery_swaps"], r.sorties.size() - 1);
  ASSERT_EQ(summary["sorties"].size(), r.sorties.size());
  EXPECT_NEAR(summary["sorties"][0]["flight_s"].get<double>(), r.sorties[0].landing_t - r.sorties[0].takeoff_t, 1e-9);
  EXPECT_NEAR(summary["mission_duration_s"].get<double>(), r.flight_time_s + swaps * c.mission.battery_swap_s, 1e-6);
  EXPECT_TRUE(summary["coverage"].back().contains("flight_t"));
  if (!summary["t50_s"].is_null()) {
    EXPECT_LE(summary["t50_flight_s"].get<double>(), summary["t50_s"].get<double>());
  }
}

INSTANTIATE_TEST_SUITE_P(All, Batteries, ::testing::Values("particle", "frontier", "nbvp"));

TEST(Termination, ASealedPocketEndsWithAReasonNotAHang) {
  // A closed hollow box: its inside stays unknown and unreachable for good.
  const auto world = groundAnd("pocket", AlignedBox3d(Vector3d(-3, -3, 0), Vector3d(3, 3, 4)));
  config::MissionConfig c = smallConfig();
  c.mission.max_rounds = 1000;
  c.mission.flight_time_budget_s = 900.0;
  for (const char* planner : {"particle", "fuel", "frontier"}) {
    mission::ExplorationMission run(c, world, planner);
    const mission::MissionResult r = run.run();
    EXPECT_TRUE(r.collisions.empty()) << planner;
    EXPECT_TRUE(r.landed_home) << planner;
    EXPECT_NE(r.termination, "round limit") << planner;
  }
}

// ---- fault injection: the mission carries on, or ends safely at home ------------------------

TEST(Faults, NoisySensingAndABackendLostMidRunStillExploreSafely) {
  config::MissionConfig c = smallConfig();
  c.hokuyo.noise = {0.05, 0.3};               // 5 cm range noise, 30 % of the beams dropped
  c.localisation.position_noise = 0.05;       // 5 cm
  c.localisation.yaw_noise = M_PI / 180.0;    // 1 degree
  c.particle.inject_backend_failure_round = 2;
  c.particle.simulate_below_unknown = 0.0;  // every round simulates: round 2's backend must run to fail
  mission::ExplorationMission run(c, smallWorld(), "particle");
  const mission::MissionResult r = run.run();
  expectSafeAndHome(r);
  EXPECT_GE(r.rounds, 3);  // it carried on after the failure
  EXPECT_NE(r.backend.find("failed at round 2"), std::string::npos) << r.backend;
}

TEST(Faults, PlannerTimeOutsEndTheMissionSafelyAtHome) {
  config::MissionConfig c = smallConfig();
  c.planning.time_budget_s = 1e-4;  // OMPL gives up on nearly every query
  for (const char* planner : {"particle", "frontier"}) {
    mission::ExplorationMission run(c, smallWorld(), planner);
    const mission::MissionResult r = run.run();
    EXPECT_TRUE(r.collisions.empty()) << planner;
    EXPECT_TRUE(r.landed_home) << planner << ": " << r.termination;
    EXPECT_FALSE(r.termination.empty()) << planner;
  }
}

// A beam over home: the start check sees it as a ceiling, and the climb ends halfway up to it,
// never touching it. A flight given a start that was not checked (as the climb was before
// freeStart) hits it, and the contact says when, where and in which phase.
TEST(Faults, AContactIsRecordedWithItsPhaseAndWhatTheMapSaid) {
  const sim_world::World world = groundAnd("beam over home", AlignedBox3d(Vector3d(-11, -11, 4), Vector3d(-7, -7, 4.5)));
  config::MissionConfig c = smallConfig();
  c.mission.max_rounds = 1;
  mission::ExplorationMission checked(c, world, "frontier");
  EXPECT_NEAR(checked.start().climb_top.z(), 2.0, 1e-6) << "halfway to the beam";
  EXPECT_TRUE(checked.run().collisions.empty());

  sim_world::Start unchecked = checked.start();
  unchecked.climb_top.z() = 8.0;  // through the beam
  mapping::OccupancyMap map(c.map);
  mapping::FusedCloud cloud(c.map);
  mission::MissionResult r;
  const mission::MissionProgress no_progress;  // the flight keeps a reference
  mission::Flight flight(c, world, unchecked, map, cloud, r, no_progress, false);
  flight.fly(mission::straightRoute(flight.pose(), unchecked.climb_top, c.planning.limits), "take-off",
             /*revalidate=*/false);
  ASSERT_FALSE(r.collisions.empty());
  const mission::Contact& first = r.collisions.front();
  EXPECT_EQ(first.phase, "take-off");
  EXPECT_NEAR(first.position.x(), -9.0, 1e-6);
  EXPECT_LT(first.position.z(), 4.5);
  EXPECT_GT(first.t, 0.0);
  const nlohmann::json summary = mission::summaryJson(r);
  EXPECT_EQ(summary["collisions"], r.collisions.size());
  EXPECT_EQ(summary["contacts"][0]["phase"], "take-off");
  EXPECT_EQ(summary["contacts"][0]["map_free"], first.map_free);
}

// A wall 0.9 m beside the take-off column: once scanned, the cells on its face lie within the
// vehicle's 0.8 m (radius and margin), and the vehicle moves off to where it is free with a
// map cell to spare, so that the next hits on the face do not close it in again. The free
// bubble holds no surface (sim_world::freeStart: 0.9 m here), so the fan turns with the mount
// and sees above the vehicle too, which the fixed downward fan leaves unknown.
TEST(Escape, AVehicleTooCloseToAWallMovesOffWithACellToSpare) {
  const sim_world::World world = groundAnd("wall beside home", AlignedBox3d(Vector3d(-12, -8.1, 0), Vector3d(-6, -7.9, 12)));
  config::MissionConfig c = smallConfig();
  c.mission.max_rounds = 1;
  c.hokuyo.motion = sim_world::Hokuyo2DParams::Motion::Rotating;
  mission::ExplorationMission run(c, world, "frontier");
  const mission::MissionResult r = run.run();
  EXPECT_TRUE(r.collisions.empty());
  EXPECT_EQ(r.termination.find("stuck"), std::string::npos) << r.termination;
  // The face's cells start 0.75 m from the column: just free is 0.25 m off it, with a cell to
  // spare 0.5 m.
  double farthest = 0.0;
  for (const sim_world::Pose& p : r.trajectory) farthest = std::max(farthest, -9.0 - p.position.y());
  EXPECT_NEAR(farthest, 0.5, 0.02);
}

TEST(Termination, UnknownPlannerIsAClearError) {
  mission::ExplorationMission run(smallConfig(), smallWorld(), "greedy");
  try {
    run.run();
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("greedy"), std::string::npos);
  }
}

}  // namespace

namespace {

/// The fastest the vehicle moved between two recorded poses, m/s.
double peakSpeed(const mission::MissionResult& r) {
  double peak = 0.0;
  for (std::size_t i = 1; i < r.trajectory.size(); ++i) {
    const double dt = r.trajectory[i].t - r.trajectory[i - 1].t;
    if (dt > 0.0) peak = std::max(peak, (r.trajectory[i].position - r.trajectory[i - 1].position).norm() / dt);
  }
  return peak;
}

}  // namespace

// Flying through (the default), a route planned ahead and ready before the vehicle reaches the
// end of the one it flies is joined to it in flight: the vehicle keeps its speed, never above
// vmax, and touches nothing. Rest to rest, no route is joined.
TEST(FlyThrough, RoutesPlannedAheadAreJoinedInFlight) {
  config::MissionConfig c = smallConfig();
  c.loop.plan_ahead_factor = 1.5;
  c.planning.limits.fly_through = true;
  const mission::MissionResult joined = mission::ExplorationMission(c, smallWorld(), "particle").run();
  expectSafeAndHome(joined);
  EXPECT_GT(joined.route_joins, 0) << joined.rounds;
  EXPECT_LE(joined.route_joins, joined.rounds_planned_ahead);
  EXPECT_EQ(mission::summaryJson(joined)["route_joins"], joined.route_joins);
  EXPECT_LE(peakSpeed(joined), c.planning.limits.vmax + 1e-6);

  c.planning.limits.fly_through = false;
  const mission::MissionResult stopping = mission::ExplorationMission(c, smallWorld(), "particle").run();
  expectSafeAndHome(stopping);
  EXPECT_EQ(stopping.route_joins, 0);
  EXPECT_LE(peakSpeed(stopping), c.planning.limits.vmax + 1e-6);
}
