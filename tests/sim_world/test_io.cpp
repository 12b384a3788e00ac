// Worlds from mesh and point-cloud files, broken files rejected by name, and exports.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <vector>

#include "sim_world/world.hpp"

using sim_world::World;
using Eigen::Vector3d;
namespace fs = std::filesystem;

namespace {

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sim_world_io_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& bytes) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  fs::path dir_;
};

/// Binary STL of a 2 m cube at the origin, optionally cut short.
std::string binaryStlCube(std::size_t keep_bytes = std::string::npos) {
  const auto cube = sim_world::makeBox({Vector3d(0, 0, 0), Vector3d(2, 2, 2)});
  std::string s(80, ' ');
  const std::uint32_t n = static_cast<std::uint32_t>(cube.triangles.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (std::size_t i = 0; i < cube.triangles.size(); ++i) {
    float f[12];
    const Vector3d nn = cube.normal(i).normalized();
    for (int k = 0; k < 3; ++k) f[k] = static_cast<float>(nn[k]);
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) f[3 + 3 * v + k] = static_cast<float>(cube.vertices[cube.triangles[i][v]][k]);
    s.append(reinterpret_cast<const char*>(f), sizeof f);
    s.append(2, '\0');
  }
  return s.substr(0, keep_bytes);
}

void expectRejected(const fs::path& file, const std::string& hint) {
  try {
    World::fromFile(file);
    FAIL() << "accepted " << file;
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(hint), std::string::npos) << msg;
  }
}

}  // namespace

TEST_F(Files, BinaryAndAsciiStlLoad) {
  const World b = World::fromFile(write("cube.stl", binaryStlCube()));
  EXPECT_EQ(b.mesh().triangles.size(), 12u);
  EXPECT_EQ(b.name(), "cube");
  EXPECT_TRUE(b.box().min().isApprox(Vector3d(-2, -2, 0)));
  EXPECT_TRUE(b.box().max().isApprox(Vector3d(4, 4, 4)));
  EXPECT_NEAR(*b.raycast(Vector3d(1, 1, 3.5), -Vector3d::UnitZ(), 5.0), 1.5, 1e-6);
  const World a = World::fromFile(write("tri.stl",
                                        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 1\nvertex 4 0 1\n"
                                        "vertex 0 4 1\nendloop\nendfacet\nendsolid t\n"));
  EXPECT_EQ(a.mesh().triangles.size(), 1u);
  EXPECT_NEAR(*a.raycast(Vector3d(1, 1, 5), -Vector3d::UnitZ(), 10.0), 4.0, 1e-6);
  // The closed cube has an inside; the lone triangle has none, so nothing under it is solid.
  EXPECT_TRUE(b.hasSolidInteriors());
  EXPECT_TRUE(b.insideSolid(Vector3d(1, 1, 1)));
  EXPECT_TRUE(b.collides(Vector3d(1, 1, 1), 0.2));
  EXPECT_FALSE(a.hasSolidInteriors());
  EXPECT_FALSE(a.insideSolid(Vector3d(1, 1, 0.5)));
  EXPECT_FALSE(a.collides(Vector3d(1, 1, 0.5), 0.2));
  // A cube with one triangle turned inside out is not consistently oriented.
  auto cube = sim_world::makeBox({Vector3d(0, 0, 0), Vector3d(2, 2, 2)});
  std::ostringstream obj;
  for (const auto& v : cube.vertices) obj << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  std::swap(cube.triangles[0][1], cube.triangles[0][2]);
  for (const auto& t : cube.triangles) obj << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  EXPECT_FALSE(World::fromFile(write("flipped.obj", obj.str())).hasSolidInteriors());
}

TEST_F(Files, BrokenMissingEmptyAndDirectoryAreRejectedByName) {
  expectRejected(dir_ / "nowhere.stl", "does not exist");
  expectRejected(dir_, "directory");
  expectRejected(write("empty.obj", ""), "empty");
  expectRejected(write("cut.stl", binaryStlCube(84 + 50 * 5 + 20)), "could not be read");
  expectRejected(write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"), "could not be read");
  expectRejected(write("words.obj", "this is not a mesh\n"), "could not be read");
  expectRejected(write("cloud.xyz", "1 2 3\n"), "unsupported extension");
  expectRejected(write("short.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                    "WIDTH 100\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 100\nDATA ascii\n1 2 3\n"),
                 "short.pcd");
}

TEST_F(Files, PointCloudsBecomeSolidVoxels) {
  // A 4 m x 4 m patch of points at z = 1.05: one layer of 0.2 m voxels, top at 1.2 m.
  std::ostringstream pts;
  int n = 0;
  for (double x = 0.05; x < 4.0; x += 0.1)
    for (double y = 0.05; y < 4.0; y += 0.1, ++n) pts << x << ' ' << y << " 1.05\n";
  const std::string header = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                             std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                             std::to_string(n) + "\nDATA ascii\n";
  const World pcd = World::fromFile(write("patch.pcd", header + pts.str()));
  EXPECT_NEAR(*pcd.raycast(Vector3d(2.1, 2.1, 5), -Vector3d::UnitZ(), 10.0), 5.0 - 1.2, 1e-5);
  EXPECT_NEAR(*pcd.raycast(Vector3d(2.1, 2.1, -3), Vector3d::UnitZ(), 10.0), 3.0 + 1.0, 1e-5);
  EXPECT_TRUE(pcd.insideSolid(Vector3d(2.1, 2.1, 1.1)));
  EXPECT_EQ(pcd.mesh().triangles.size(), 2u * (2 * 20 * 20 + 4 * 20)) << "only the outer faces";

  const std::string ply = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(n) +
                          "\nproperty float x\nproperty float y\nproperty float z\nend_header\n" + pts.str();
  const World cloud = World::fromFile(write("patch.ply", ply));
  EXPECT_NEAR(*cloud.raycast(Vector3d(2.1, 2.1, 5), -Vector3d::UnitZ(), 10.0), 5.0 - 1.2, 1e-5);
  EXPECT_THROW(World::fromFile(dir_ / "patch.ply", {}, {0.0}), std::invalid_argument);

  // The same points read by another module's reader (a LAS/LAZ file): the same world.
  std::vector<Vector3d> points;
  for (double x = 0.05; x < 4.0; x += 0.1)
    for (double y = 0.05; y < 4.0; y += 0.1) points.emplace_back(x, y, 1.05);
  const World read = World::fromCloud(dir_ / "patch.laz", points);
  EXPECT_EQ(read.name(), "patch");
  EXPECT_EQ(read.mesh().vertices, pcd.mesh().vertices);
  EXPECT_EQ(read.mesh().triangles, pcd.mesh().triangles);
  EXPECT_TRUE(read.box().isApprox(pcd.box()));
  EXPECT_TRUE(read.insideSolid(Vector3d(2.1, 2.1, 1.1)));
  try {
    World::fromCloud(dir_ / "far.laz", {Vector3d(0, 5.4e6, 0)});
    ADD_FAILURE() << "a point 5400 km away accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("far.laz"), std::string::npos) << e.what();
  }
  expectRejected(write("bad.ply", "ply\nformat ascii 1.0\nelement vertex 50\nproperty float x\nend_header\n1\n"),
                 "bad.ply");
}

TEST_F(Files, ExportsRoundTrip) {
  const World w = World::procedural("industrial", 4);
  for (const std::string ext : {".ply", ".obj"}) {
    const fs::path f = dir_ / ("world" + ext);
    w.exportMesh(f);
    const World back = World::fromFile(f, w.box());
    EXPECT_EQ(back.mesh().triangles.size(), w.mesh().triangles.size()) << ext;
    EXPECT_NEAR(back.mesh().area(), w.mesh().area(), 1e-3 * w.mesh().area()) << ext;
    EXPECT_TRUE(back.homePosition().isApprox(w.homePosition(), 1e-6)) << "the same corner, on the ground";
    const Vector3d o(0.3, 0.2, 31.0);
    EXPECT_NEAR(*back.raycast(o, -Vector3d::UnitZ(), 40.0), *w.raycast(o, -Vector3d::UnitZ(), 40.0), 1e-4);
  }
  EXPECT_FALSE(fs::exists(dir_ / "world.ply.tmp"));
  const fs::path gt = dir_ / "truth.pcd";
  w.exportGroundTruth(gt, 0.5);
  const World cloud = World::fromFile(gt, w.box(), {0.5});
  EXPECT_GT(cloud.mesh().triangles.size(), 1000u);
  std::ifstream in(gt);
  std::string line;
  std::size_t points = 0;
  while (std::getline(in, line) && line.rfind("DATA", 0) != 0)
    if (line.rfind("POINTS ", 0) == 0) points = std::stoul(line.substr(7));
  EXPECT_EQ(points, w.surfaceSamples(0.5, 0).size());
  EXPECT_THROW(w.exportMesh(dir_ / "world.stl"), std::invalid_argument);
  EXPECT_THROW(w.exportGroundTruth(dir_ / "truth.ply", 1.0), std::invalid_argument);
}
