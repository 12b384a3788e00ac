// World files in the frame, units and box they come in: turned upright, scaled, boxed, floored.
#include <gtest/gtest.h>

#include <fstream>
#include <vector>

#include "../support/stl_fixtures.hpp"
#include "../support/temp_dir.hpp"
#include "sim_world/world.hpp"

using sim_world::UpAxis;
using sim_world::World;
using sim_world::WorldSettings;
using Eigen::Vector3d;
namespace fs = std::filesystem;

namespace {

class WorldFiles : public nbv_test::TempDirTest {
 protected:
  WorldFiles() : TempDirTest("sim_world_settings_") {}
};

/// A tower 1 x 2 m in plan and 5 m tall, closed, z up.
sim_world::TriangleMesh tower() { return sim_world::makeBox({Vector3d(0, 0, 0), Vector3d(1, 2, 5)}); }

WorldSettings up(UpAxis axis) {
  WorldSettings s;
  s.up_axis = axis;
  return s;
}

}  // namespace

TEST_F(WorldFiles, AYUpMeshStandsUprightWithUpAxisY) {
  const fs::path file = dir_ / "tower.stl";
  nbv_test::writeYUpStl(tower(), file);
  // Read as z up, it lies on its side: 5 m long along -y, 2 m tall.
  const World lying = World::fromFile(file);
  EXPECT_NEAR(lying.mesh().bounds().sizes().z(), 2.0, 1e-6);
  EXPECT_NEAR(lying.mesh().bounds().sizes().y(), 5.0, 1e-6);
  // With up_axis y it stands: the file's y becomes z, the tower is 5 m tall and still closed.
  const World standing = World::fromFile(file, up(UpAxis::PlusY));
  const Eigen::AlignedBox3d b = standing.mesh().bounds();
  EXPECT_TRUE(b.min().isApprox(Vector3d(0, 0, 0), 1e-6)) << b.min().transpose();
  EXPECT_TRUE(b.max().isApprox(Vector3d(1, 2, 5), 1e-6)) << b.max().transpose();
  EXPECT_TRUE(standing.hasSolidInteriors()) << "a proper turn keeps the faces outward";
  EXPECT_TRUE(standing.insideSolid(Vector3d(0.5, 1, 2.5)));
  EXPECT_NEAR(*standing.raycast(Vector3d(0.5, 1, 9), -Vector3d::UnitZ(), 20), 4.0, 1e-5) << "its top at 5 m";
  // The derived box: 2 m around and above, the floor on the lowest point.
  EXPECT_TRUE(standing.box().min().isApprox(Vector3d(-2, -2, 0)));
  EXPECT_TRUE(standing.box().max().isApprox(Vector3d(3, 4, 7)));
}

TEST_F(WorldFiles, ACloudReadElsewhereIsPlacedByTheSameSettings) {
  // A pillar 1 x 1 m and 4 m tall as a Y-up cloud in millimetres (file x, y, z = x, z, -y), as
  // a LAS/LAZ file read by mapping's reader would hand it over.
  std::vector<Vector3d> points;
  for (double x = 0.05; x < 1.0; x += 0.1)
    for (double y = 0.05; y < 1.0; y += 0.1)
      for (double z = 0.05; z < 4.0; z += 0.1) points.emplace_back(1000 * x, 1000 * z, -1000 * y);
  WorldSettings s = up(UpAxis::PlusY);
  s.units = sim_world::LengthUnit::Millimetre;
  s.home = Vector3d(-1.5, -1.5, 0);
  const World pillar = World::fromCloud(dir_ / "pillar.laz", points, s);
  EXPECT_EQ(pillar.name(), "pillar");
  EXPECT_NEAR(pillar.mesh().bounds().sizes().z(), 4.0, 1e-6) << "upright, in metres";
  EXPECT_TRUE(pillar.insideSolid(Vector3d(0.5, 0.5, 2.0)));
  EXPECT_TRUE(pillar.homePosition().isApprox(*s.home));
  s.home = Vector3d(50, 0, 0);
  try {
    World::fromCloud(dir_ / "pillar.laz", points, s);
    ADD_FAILURE() << "a home outside the derived box";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pillar.laz': home_m (50, 0, 0) lies outside the box derived from it"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(WorldFiles, EveryUpAxisTakesItsAxisToZ) {
  const std::pair<UpAxis, Vector3d> axes[] = {{UpAxis::PlusX, Vector3d::UnitX()},  {UpAxis::MinusX, -Vector3d::UnitX()},
                                              {UpAxis::PlusY, Vector3d::UnitY()},  {UpAxis::MinusY, -Vector3d::UnitY()},
                                              {UpAxis::PlusZ, Vector3d::UnitZ()},  {UpAxis::MinusZ, -Vector3d::UnitZ()}};
  for (const auto& [axis, v] : axes) {
    const Eigen::Matrix3d r = sim_world::upAxisRotation(axis);
    EXPECT_TRUE((r * v).isApprox(Vector3d::UnitZ())) << static_cast<int>(axis);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12) << "a turn, not a mirror";
  }
}

TEST_F(WorldFiles, UnitsAndScaleMakeMetres) {
  const fs::path file = dir_ / "tower_mm.stl";
  nbv_test::writeYUpStl(tower(), file, 1000.0);
  WorldSettings s = up(UpAxis::PlusY);
  s.units = sim_world::LengthUnit::Millimetre;
  EXPECT_NEAR(World::fromFile(file, s).mesh().bounds().sizes().z(), 5.0, 1e-6);
  s.scale = 2.0;  // after the unit
  EXPECT_NEAR(World::fromFile(file, s).mesh().bounds().sizes().z(), 10.0, 1e-6);
  s.units = sim_world::LengthUnit::Centimetre;
  EXPECT_NEAR(World::fromFile(file, s).mesh().bounds().sizes().z(), 100.0, 1e-6);
}

TEST_F(WorldFiles, AFloorIsAddedUnderAMeshWithoutOne) {
  const fs::path file = dir_ / "maze.stl";
  nbv_test::writeYUpStl(nbv_test::serpentineMaze(), file);
  WorldSettings s = up(UpAxis::PlusY);
  const World bare = World::fromFile(file, s);
  EXPECT_FALSE(bare.hasSolidInteriors()) << "single-sided walls are not closed";
  EXPECT_FALSE(bare.raycast(Vector3d(1.5, 1.5, 1), -Vector3d::UnitZ(), 10)) << "nothing under the corridor";
  s.floor = true;
  const World floored = World::fromFile(file, s);
  EXPECT_NEAR(*floored.raycast(Vector3d(1.5, 1.5, 1), -Vector3d::UnitZ(), 10), 1.0, 1e-5) << "the slab's top at the box floor";
  EXPECT_FALSE(floored.hasSolidInteriors());
  // A closed mesh stays solid with its floor: the slab is closed too.
  const fs::path closed = dir_ / "tower.stl";
  nbv_test::writeYUpStl(tower(), closed);
  WorldSettings t = up(UpAxis::PlusY);
  t.floor = true;
  const World solid = World::fromFile(closed, t);
  EXPECT_TRUE(solid.hasSolidInteriors());
  EXPECT_TRUE(solid.insideSolid(Vector3d(-1, -1, -0.2))) << "inside the slab";
  EXPECT_FALSE(solid.insideSolid(Vector3d(-1, -1, 0.2)));
}

TEST_F(WorldFiles, AGivenBoxAndHomeAreKept) {
  const fs::path file = dir_ / "maze.stl";
  nbv_test::writeYUpStl(nbv_test::serpentineMaze(), file);
  WorldSettings s = up(UpAxis::PlusY);
  s.box_min = Vector3d(0, 0, 0);
  s.box_max = Vector3d(12, 9, 2.5);
  s.home = Vector3d(4.5, 7.5, 0);
  const World w = World::fromFile(file, s);
  EXPECT_TRUE(w.box().isApprox(Eigen::AlignedBox3d(*s.box_min, *s.box_max)));
  EXPECT_TRUE(w.homePosition().isApprox(*s.home));
  s.box_margin_m = 0.5;
  s.box_min.reset();
  s.box_max.reset();
  s.home.reset();
  const World derived = World::fromFile(file, s);
  EXPECT_TRUE(derived.box().min().isApprox(Vector3d(-0.5, -0.5, 0)));
  EXPECT_TRUE(derived.box().max().isApprox(Vector3d(12.5, 9.5, 3.0)));
}

TEST_F(WorldFiles, BadSettingsAreRefusedByName) {
  const fs::path file = dir_ / "maze.stl";
  nbv_test::writeYUpStl(nbv_test::serpentineMaze(), file);
  const auto refused = [&](const WorldSettings& s, const std::string& what) {
    try {
      World::fromFile(file, s);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  WorldSettings s;
  s.scale = 0.0;
  refused(s, "scale must be > 0, got 0");
  s = {};
  s.scale = -2.0;
  refused(s, "scale must be > 0, got -2");
  s = {};
  s.box_min = Vector3d(0, 0, 0);
  refused(s, "box_min_m is given without box_max_m");
  s.box_max = Vector3d(10, -1, 3);
  refused(s, "box_min_m (0, 0, 0) must be below box_max_m (10, -1, 3)");
  s.box_max = Vector3d(10, 10, 3);
  s.home = Vector3d(11, 5, 0);
  refused(s, "home_m (11, 5, 0) lies outside the box box_min_m (0, 0, 0) - box_max_m (10, 10, 3)");
  s = {};
  s.home = Vector3d(50, 5, 0);  // outside the derived box
  refused(s, "maze.stl': home_m (50, 5, 0) lies outside the box derived from it");
}

TEST(WorldSettingsFiles, TheSidecarSitsBesideTheWorldFile) {
  EXPECT_EQ(sim_world::sidecarPath("/data/maps/maze.stl"), fs::path("/data/maps/maze.yaml"));
  EXPECT_EQ(sim_world::sidecarPath("tunnel.PCD"), fs::path("tunnel.yaml"));
}
