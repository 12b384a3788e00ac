// Worlds as users bring them (issue 32), flown end to end: a Y-up maze of single-sided walls
// with no floor, set up by its sidecar; a point-cloud world; a home inside a wall.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../support/las_file.hpp"
#include "../support/stl_fixtures.hpp"
#include "../support/temp_dir.hpp"
#include "mapping/cloud_io.hpp"
#include "mission/exploration_mission.hpp"
#include "mission/explore_outputs.hpp"
#include "mission/world_loading.hpp"

namespace fs = std::filesystem;
using Eigen::AlignedBox3d;
using Eigen::Vector3d;

namespace {

class WorldFiles : public nbv_test::TempDirTest {
 protected:
  WorldFiles() : TempDirTest("nbv_world_files_") {}
};

/// The indoor mission of bench/explore_indoor.yaml, lighter: FUEL's depth camera (80 x 60 deg
/// to 4.5 m) at 10 Hz, the indoor vehicle, the frontier planner's distances for rooms.
const char* kIndoorMission =
    "mission:\n  sensor: depth_camera\n  flight_time_budget_s: 400\n  reserve_s: 30\n"
    "sensors:\n  depth_camera:\n    preset: indoor_80x60\n    rate_hz: 10\n"
    "vehicle:\n  size_m: [0.2, 0.2, 0.2]\n  safety_margin_m: 0.15\n"
    "mapping:\n  resolution_m: 0.2\n"
    "frontier:\n  goal_radius_m: 1.5\n  min_goal_distance_m: 1.0\n"
    "coverage:\n  samples_per_m2: 4\n";

}  // namespace

TEST_F(WorldFiles, AYUpMazeOfSingleSidedWallsIsExploredWithTheDepthCameraWithoutContact) {
  const fs::path maze = dir_ / "maze.stl";
  nbv_test::writeYUpStl(nbv_test::serpentineMaze(), maze, 1000.0);  // in millimetres
  // The sidecar: its frame, units and box (the walls' top: the vehicle stays in the corridors).
  write("maze.yaml", "up_axis: y\nunits: mm\nbox_min_m: [0, 0, 0]\nbox_max_m: [12, 9, 2.5]\n");
  const config::MissionConfig config = mission::loadRunConfig(maze.string(), write("m.yaml", kIndoorMission).string());
  const sim_world::World world = mission::loadMissionWorld(maze.string(), config);
  EXPECT_TRUE(world.mesh().bounds().isApprox(AlignedBox3d(Vector3d(0, 0, 0), Vector3d(12, 9, 2.5)), 1e-6))
      << "upright, in metres";
  EXPECT_FALSE(world.hasSolidInteriors());

  mission::ExplorationMission run(config, world, "frontier");
  const mission::MissionResult r = run.run();
  EXPECT_TRUE(r.collisions.empty()) << r.collisions.size() << " contacts, the first at "
                                    << r.collisions.front().position.transpose();
  EXPECT_GE(r.coverage.last().surface, 0.8) << r.termination;
  EXPECT_TRUE(r.landed_home);
  // Every pose stayed in the box, whose top is the walls' top: the vehicle flew the corridors.
  for (const sim_world::Pose& p : r.trajectory) ASSERT_TRUE(world.box().contains(p.position)) << p.position.transpose();
}

TEST_F(WorldFiles, APointCloudWorldIsExploredWithoutContact) {
  // A pillar field as a recorded cloud: ground points and six pillars, 0.1 m apart.
  std::ostringstream pts;
  int n = 0;
  const auto point = [&](double x, double y, double z) { pts << x << ' ' << y << ' ' << z << '\n', ++n; };
  for (double x = -10; x <= 10; x += 0.1)
    for (double y = -10; y <= 10; y += 0.1) point(x, y, 0.0);
  const Vector3d pillars[] = {{-5, -5, 0}, {0, -4, 0}, {5, -5, 0}, {-4, 4, 0}, {1, 3, 0}, {5, 5, 0}};
  for (const Vector3d& c : pillars)
    for (double z = 0; z <= 5; z += 0.1)
      for (int k = 0; k < 32; ++k) point(c.x() + 0.6 * std::cos(k * M_PI / 16), c.y() + 0.6 * std::sin(k * M_PI / 16), z);
  const fs::path cloud = write("pillars.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                              "COUNT 1 1 1\nWIDTH " + std::to_string(n) +
                                              "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
                                              "\nDATA ascii\n" + pts.str());
  config::MissionConfig config;
  config.mission.flight_time_budget_s = 150.0;
  config.mission.reserve_s = 10.0;
  config.mission.takeoff_altitude_m = 6.0;
  config.hokuyo.beams = 271;
  config.hokuyo.rate_hz = 20.0;
  config.coverage.samples_per_m2 = 2.0;
  const sim_world::World world = mission::loadMissionWorld(cloud.string(), config);
  EXPECT_TRUE(world.hasSolidInteriors()) << "voxels are closed";
  mission::ExplorationMission run(config, world, "frontier");
  const mission::MissionResult r = run.run();
  EXPECT_TRUE(r.collisions.empty());
  EXPECT_GT(r.coverage.last().surface, 0.5) << r.termination;
  EXPECT_TRUE(r.landed_home);
}

TEST_F(WorldFiles, AHomeInsideAWallIsMovedOrRefusedNeverFlown) {
  // Ground and a 1 m thick wall; the home given inside the wall.
  sim_world::TriangleMesh m = sim_world::makeBox(AlignedBox3d(Vector3d(-1, -1, -1), Vector3d(13, 13, 0)));
  m.append(sim_world::makeBox(AlignedBox3d(Vector3d(5.5, 0, 0), Vector3d(6.5, 12, 4))));
  const sim_world::World world =
      sim_world::World::fromMesh("wall", m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(12, 12, 8)), Vector3d(6, 6, 0));
  config::MissionConfig config;
  config.mission.max_rounds = 1;
  config.mission.takeoff_altitude_m = 5.0;
  config.hokuyo.beams = 271;
  config.coverage.samples_per_m2 = 1.0;
  config.particle.backend = nbv::Backend::Cpu;
  // Moved: the nearest free start is off the wall's faces by the radius and margin.
  mission::ExplorationMission run(config, world, "frontier");
  const sim_world::Start& start = run.start();
  EXPECT_GT(start.moved_m, 0.5 + 0.5);
  EXPECT_LE(start.moved_m, config.world.home_search_radius_m);
  const mission::MissionResult r = run.run();
  ASSERT_FALSE(r.trajectory.empty());
  EXPECT_TRUE(r.trajectory.front().position.isApprox(start.lift_off)) << "it took off where it was moved to";
  EXPECT_TRUE(r.collisions.empty());
  EXPECT_LT((r.trajectory.back().position - start.lift_off).norm(), 0.5) << "and landed there";
  // Refused: not moved further than world.home_search_radius_m, and nothing flown.
  config.world.home_search_radius_m = 0.5;
  try {
    mission::ExplorationMission refused(config, world, "frontier");
    FAIL() << "a home inside a wall was flown from";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the home (6, 6, 0) does not fit the vehicle"), std::string::npos)
        << e.what();
  }
}

TEST_F(WorldFiles, TheSidecarTheMissionYamlAndTheCommandLineSetTheWorldInTurn) {
  const fs::path maze = dir_ / "maze.stl";
  nbv_test::writeYUpStl(nbv_test::serpentineMaze(), maze);
  write("maze.yaml", "up_axis: y\nscale: 2\nfloor: true\n");
  config::MissionConfig c = mission::loadRunConfig(maze.string(), write("m.yaml", "world:\n  scale: 3\n").string());
  EXPECT_EQ(c.world.up_axis, sim_world::UpAxis::PlusY) << "from the sidecar";
  EXPECT_TRUE(c.world.floor);
  EXPECT_EQ(c.world.scale, 3.0) << "the mission YAML over the sidecar";
  mission::WorldOptions options;
  options.scale = "1.5";
  options.box = "0,0,0,18,14,4";
  options.home = "1.5,1.5,0";
  mission::applyWorldOptions(options, c.world);
  EXPECT_EQ(c.world.scale, 1.5) << "the command line over both";
  EXPECT_EQ(c.world.box_max, Vector3d(18, 14, 4));
  EXPECT_EQ(c.world.home, Vector3d(1.5, 1.5, 0));
  const sim_world::World w = mission::loadMissionWorld(maze.string(), c);
  EXPECT_NEAR(w.mesh().bounds().max().z(), 2.5 * 1.5, 1e-6);
  // Bad values name the option or the sidecar, the key and the value.
  const auto refused = [&](const mission::WorldOptions& o, const std::string& what) {
    sim_world::WorldSettings s;
    try {
      mission::applyWorldOptions(o, s);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  mission::WorldOptions bad;
  bad.up_axis = "w";
  refused(bad, "--up-axis:1: up_axis: expected one of +z, z, -z, +y, y, -y, +x, x, -x, got \"w\"");
  bad = {};
  bad.scale = "0";
  refused(bad, "--scale:1: scale: must be > 0, got 0");
  bad = {};
  bad.box = "0,0,0,4,4";
  refused(bad, "--box \"0,0,0,4,4\": expected 6 comma-separated numbers, got 5");
  bad = {};
  bad.box = "0,0,0,4,4,3";
  bad.home = "5,5,0";
  refused(bad, "home_m (5, 5, 0) lies outside the box");
  write("maze.yaml", "up_axis: sideways\n");
  try {
    mission::loadRunConfig(maze.string(), "");
    FAIL() << "a bad sidecar was read";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find((dir_ / "maze.yaml").string() + ":1: up_axis: expected one of"),
              std::string::npos)
        << e.what();
  }
  // A file's settings with an embedded world are refused: they would be ignored.
  config::MissionConfig embedded;
  embedded.world.up_axis = sim_world::UpAxis::PlusY;
  try {
    mission::loadMissionWorld("urban", embedded);
    FAIL() << "up_axis with an embedded world";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("world.up_axis applies to world files; 'urban' is an embedded world"),
              std::string::npos);
  }
}

TEST_F(WorldFiles, AGeoreferencedCloudWorldKeepsItsShiftForTheOutputs) {
  // A ground of RD New coordinates (EPSG:28992, 121 900 m east, 487 400 m north), as a LAS 1.2
  // survey tile: read shifted to its centre, and the shift is what summary.json carries.
  std::vector<Vector3d> pts;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) pts.emplace_back(121900.0 + 0.5 * i, 487400.0 + 0.5 * j, 11.0);
  nbv_test::LasLayout las;
  las.offset = Vector3d(121900, 487400, 0);
  las.vlrs = {{"LASF_Projection", 34735, nbv_test::geoKeyDirectory({{3072, 28992}})}};
  const fs::path tile = dir_ / "tile.las";
  std::ofstream(tile, std::ios::binary) << nbv_test::lasFile(las, pts);

  const sim_world::World world = mission::loadMissionWorld(tile.string(), config::MissionConfig{});
  const Vector3d shift = mapping::loadCloud(tile.string()).shift;
  ASSERT_GT(shift.head<2>().norm(), 1e5);  // the file's centre, not zero
  EXPECT_EQ(world.fileOrigin(), shift);
  // The world lies near the origin, and its box plus the origin is the file's (each point a
  // voxel cube of cloud_voxel_m, the box box_margin_m wider).
  const sim_world::WorldSettings settings;
  EXPECT_LT(world.box().center().head<2>().norm(), 50.0);
  EXPECT_NEAR(world.box().min().x() + world.fileOrigin().x(), 121900.0 - settings.box_margin_m,
              settings.cloud_voxel_m);

  mission::MissionResult result;
  result.planner = "frontier";
  result.world = "tile";
  const nlohmann::json summary = mission::summaryJson(result, world);
  ASSERT_TRUE(summary.contains("world_file_origin"));
  for (int a = 0; a < 3; ++a) EXPECT_EQ(summary["world_file_origin"][a].get<double>(), shift[a]);
  const sim_world::World embedded = sim_world::World::procedural("bridge", 1);
  EXPECT_EQ(embedded.fileOrigin(), Vector3d::Zero());
}
