// ExplorationRun alone: one run of the loop over a map and cloud the test owns, with the
// frontier strategy (the cheapest real one): its phases, checkpoints and resumption.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "mission/exploration_run.hpp"
#include "small_world.hpp"

namespace {

using Eigen::AlignedBox3d;
using Eigen::Vector3d;
using mission_test::blockWorld;

config::MissionConfig runConfig() {
  config::MissionConfig c = mission_test::lightConfig();
  c.mission.flight_time_budget_s = 120.0;
  c.mission.reserve_s = 10.0;
  c.mission.takeoff_altitude_m = 8.0;
  c.mission.max_rounds = 4;
  c.loop.checkpoint_interval_s = 10.0;
  const sim_world::World world = blockWorld();
  c.planning.box_min = world.box().min();
  c.planning.box_max = world.box().max();
  return c;
}

/// A run and the map and cloud it fills.
struct Loop {
  explicit Loop(const config::MissionConfig& c) : config(c), world(blockWorld()), map(c.map), cloud(c.map) {}
  mission::MissionResult run(const std::optional<mission::MissionSnapshot>& resume = {},
                             const mission::CheckpointSink& sink = {}) {
    mission::ExplorationRun r(config, "frontier", world, map, cloud, progress);
    return r.run(resume, sink);
  }
  config::MissionConfig config;
  sim_world::World world;
  mapping::OccupancyMap map;
  mapping::FusedCloud cloud;
  mission::MissionProgress progress;
};

}  // namespace

TEST(ExplorationRun, TakesOffScansRoundExploresAndLandsWhereItStarted) {
  Loop loop(runConfig());
  const mission::MissionResult r = loop.run();
  EXPECT_EQ(r.planner, "frontier");
  EXPECT_EQ(r.world, "block");
  // The climb to take-off altitude, then a whole turn at the top.
  EXPECT_NEAR(r.time_s.at("take-off"), r.time_s.at("landing"), 0.5);
  const double turn = 2.0 * M_PI / loop.config.planning.limits.yaw_rate;
  EXPECT_NEAR(r.time_s.at("initial scan"), turn, 0.5);
  EXPECT_GT(r.trajectory.front().position.z(), 0.0);
  EXPECT_NEAR(r.trajectory.front().position.z(), r.trajectory.back().position.z(), 1e-6);
  EXPECT_TRUE(r.landed_home);
  EXPECT_GE(r.rounds, 1);
  EXPECT_LE(r.rounds, loop.config.mission.max_rounds);
  EXPECT_EQ(r.round_ms.size(), std::size_t(r.rounds));
  EXPECT_TRUE(r.collisions.empty());
  EXPECT_FALSE(r.termination.empty());
}

TEST(ExplorationRun, CheckpointsComeEveryIntervalOfMissionTimeAtTheTopOfARound) {
  config::MissionConfig c = runConfig();
  c.mission.max_rounds = 8;
  c.loop.checkpoint_interval_s = 5.0;
  Loop loop(c);
  std::vector<mission::MissionSnapshot> snapshots;
  const mission::MissionResult r = loop.run({}, [&](const mission::MissionSnapshot& s) { snapshots.push_back(s); });
  ASSERT_GE(snapshots.size(), 2u) << r.termination;
  for (std::size_t i = 1; i < snapshots.size(); ++i) {
    EXPECT_GE(snapshots[i].result.flight_time_s - snapshots[i - 1].result.flight_time_s,
              loop.config.loop.checkpoint_interval_s - 1e-9);
    EXPECT_GE(snapshots[i].result.rounds, snapshots[i - 1].result.rounds);
  }
  // A snapshot's vehicle is where its trajectory ends, and the run went on from there.
  const mission::MissionSnapshot& first = snapshots.front();
  EXPECT_EQ(first.result.flight_time_s, first.result.trajectory.back().t);
  EXPECT_GT(r.trajectory.size(), first.result.trajectory.size());
}

TEST(ExplorationRun, AResumedRunGoesOnFromItsSnapshotWithoutTakingOffAgain) {
  // The first checkpoint of a run, with the map and the cloud as they stood (a checkpoint
  // keeps them beside the snapshot: map.bt, cloud.pcd).
  const std::string map_file = (std::filesystem::temp_directory_path() / "nbv_run_resume.bt").string();
  mission::MissionSnapshot snapshot;
  std::vector<Eigen::Vector3f> cloud;
  {
    Loop first(runConfig());
    bool taken = false;
    first.run({}, [&](const mission::MissionSnapshot& s) {
      if (taken) return;
      taken = true;
      snapshot = s;
      first.map.save(map_file);
      cloud = first.cloud.points();
    });
    ASSERT_TRUE(taken);
  }
  Loop second(runConfig());
  second.map = mapping::OccupancyMap::load(map_file, second.config.map);
  second.cloud.insert(cloud);
  std::filesystem::remove(map_file);
  const mission::MissionResult r = second.run(snapshot);
  ASSERT_GE(r.trajectory.size(), snapshot.result.trajectory.size());
  for (std::size_t i = 0; i < snapshot.result.trajectory.size(); ++i) {
    EXPECT_EQ(r.trajectory[i].t, snapshot.result.trajectory[i].t);
  }
  EXPECT_NEAR(r.time_s.at("take-off"), snapshot.result.time_s.at("take-off"), 1e-9);
  EXPECT_NEAR(r.time_s.at("initial scan"), snapshot.result.time_s.at("initial scan"), 1e-9);
  EXPECT_GT(r.rounds, snapshot.result.rounds);
  EXPECT_TRUE(r.landed_home);
  EXPECT_TRUE(r.collisions.empty());
}
