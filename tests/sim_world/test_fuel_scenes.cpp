// FUEL's benchmark scenes (fuel_bridge, fuel_maze) and the maze generator behind the maze.
#include <gtest/gtest.h>

#include <queue>
#include <set>

#include "sim_world/catalog.hpp"
#include "sim_world/maze.hpp"
#include "sim_world/world.hpp"

using Eigen::Vector3d;
using sim_world::World;

namespace {

/// Links between neighbouring cells of a maze world that a level ray 1 m above the floor
/// passes from centre to centre; the cells are (i, j) with centres from the maze's geometry.
struct MazeGraph {
  int nx, ny;
  std::vector<std::vector<int>> links;  ///< per cell index i + nx * j, its open neighbours
  int open = 0;                         ///< open links in all
};

MazeGraph openLinks(const World& w, const sim_world::Maze& m, double wall) {
  MazeGraph g{m.cells.x(), m.cells.y(), std::vector<std::vector<int>>(m.cells.x() * m.cells.y())};
  const auto centre = [&](int i, int j) {
    return Vector3d(m.box.min().x() + i * (m.cell_size_x_m + wall) + m.cell_size_x_m / 2,
                    m.box.min().y() + j * (m.cell_size_y_m + wall) + m.cell_size_y_m / 2, m.box.min().z() + 1.0);
  };
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j)
      for (const auto& [di, dj] : {std::pair{1, 0}, std::pair{0, 1}}) {
        if (i + di >= g.nx || j + dj >= g.ny) continue;
        const Vector3d a = centre(i, j), b = centre(i + di, j + dj);
        if (w.raycast(a, (b - a).normalized(), (b - a).norm())) continue;
        g.links[i + g.nx * j].push_back(i + di + g.nx * (j + dj));
        g.links[i + di + g.nx * (j + dj)].push_back(i + g.nx * j);
        ++g.open;
      }
  return g;
}

int reachableCells(const MazeGraph& g) {
  std::vector<bool> seen(g.links.size(), false);
  std::queue<int> q;
  q.push(0);
  seen[0] = true;
  int n = 0;
  while (!q.empty()) {
    const int c = q.front();
    q.pop();
    ++n;
    for (int d : g.links[c])
      if (!seen[d]) seen[d] = true, q.push(d);
  }
  return n;
}

World mazeWorld(const sim_world::Maze& m) { return World::fromMesh("maze", m.mesh, m.box, m.home); }

}  // namespace

TEST(Maze, APerfectMazeLinksEveryCellByExactlyOneWay) {
  sim_world::MazeParams p;
  p.loop_share = 0.0;
  p.seed = 4;
  const sim_world::Maze m = sim_world::makeMaze(p);
  EXPECT_EQ(m.cells, Eigen::Vector2i(4, 19));  // (20 + 0.2) / 4.2 and (80 + 0.2) / 4.2 cells
  EXPECT_GE(m.cell_size_x_m, p.corridor_width_m);
  EXPECT_GE(m.cell_size_y_m, p.corridor_width_m);
  const MazeGraph g = openLinks(mazeWorld(m), m, p.wall_thickness_m);
  EXPECT_EQ(reachableCells(g), 4 * 19);
  EXPECT_EQ(g.open, 4 * 19 - 1) << "a spanning tree";
}

TEST(Maze, LoopsOpenMoreWaysAndTheSeedDrawsThem) {
  sim_world::MazeParams p;
  p.loop_share = 0.3;
  const sim_world::Maze m = sim_world::makeMaze(p);
  const MazeGraph g = openLinks(mazeWorld(m), m, p.wall_thickness_m);
  EXPECT_EQ(reachableCells(g), 4 * 19);
  EXPECT_GT(g.open, 4 * 19 - 1 + 8);
  p.seed = 2;
  EXPECT_NE(sim_world::makeMaze(p).mesh.vertices, m.mesh.vertices);
  EXPECT_EQ(sim_world::makeMaze(p).mesh.vertices, sim_world::makeMaze(p).mesh.vertices);
}

TEST(Maze, FalconsMazeBuildsWithWallsBelowTheTopAndSamplesInTheBox) {
  sim_world::MazeParams p;  // FALCON's maze: 34.6 x 34.6 x 2 m
  p.box = Eigen::AlignedBox3d(Vector3d(0, 0, 0), Vector3d(34.6, 34.6, 2.0));
  p.wall_height_m = 1.5;
  p.corridor_width_m = 2.0;
  const sim_world::Maze m = sim_world::makeMaze(p);
  EXPECT_EQ(m.cells, Eigen::Vector2i(15, 15));
  const World w = mazeWorld(m);
  const Vector3d post = m.home + Vector3d(m.cell_size_x_m + p.wall_thickness_m, m.cell_size_y_m + p.wall_thickness_m, 0) / 2;
  EXPECT_NEAR(*w.raycast(post + Vector3d(0, 0, 1.9), -Vector3d::UnitZ(), 3.0), 0.4, 1e-6)
      << "the post at the home cell's corner is 1.5 m high";
  const auto samples = w.surfaceSamples(2.0, 1);
  ASSERT_FALSE(samples.empty());
  for (const Vector3d& s : samples) ASSERT_TRUE(m.box.contains(s));
}

TEST(Maze, BadParametersNameTheField) {
  const auto message = [](sim_world::MazeParams p) {
    try {
      sim_world::makeMaze(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  sim_world::MazeParams p;
  p.corridor_width_m = 0;
  EXPECT_NE(message(p).find("corridor_width_m"), std::string::npos);
  p = {};
  p.loop_share = 1.5;
  EXPECT_NE(message(p).find("loop_share"), std::string::npos);
  p = {};
  p.wall_height_m = -1;
  EXPECT_NE(message(p).find("wall_height_m"), std::string::npos);
  p = {};
  p.corridor_width_m = 30;
  EXPECT_NE(message(p).find("no corridor"), std::string::npos);
}

TEST(FuelScenes, AreListedAndHaveFuelsBoxes) {
  std::set<std::string> names;
  for (const auto& e : sim_world::catalog()) names.insert(e.name);
  EXPECT_EQ(names.count("fuel_bridge"), 1u);
  EXPECT_EQ(names.count("fuel_maze"), 1u);
  EXPECT_TRUE(World::procedural("fuel_bridge", 1).box().sizes().isApprox(Vector3d(10, 20, 5)));
  EXPECT_TRUE(World::procedural("fuel_maze", 1).box().sizes().isApprox(Vector3d(20, 80, 3)));
}

TEST(FuelScenes, HomeHasRoomToTakeOffAndTheSeedDrawsTheScene) {
  for (const char* name : {"fuel_bridge", "fuel_maze"}) {
    for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
      const World w = World::procedural(name, seed);
      const Vector3d home = w.homePosition();
      EXPECT_NEAR(*w.raycast(home + Vector3d(0, 0, 1), -Vector3d::UnitZ(), 2.0), 1.0, 1e-6) << name << " on the ground";
      for (double h = 0.75; h < 2.0; h += 0.25)
        EXPECT_FALSE(w.collides(home + Vector3d(0, 0, h), 0.6)) << name << " seed " << seed << " at " << h << " m";
    }
    EXPECT_NE(World::procedural(name, 1).mesh().vertices, World::procedural(name, 2).mesh().vertices) << name;
    EXPECT_EQ(World::procedural(name, 3).mesh().vertices, World::procedural(name, 3).mesh().vertices) << name;
  }
}

TEST(FuelScenes, TheBridgeDeckSpansOpenAirThatTheVehicleCanFlyThrough) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const World w = World::procedural("fuel_bridge", seed);
    int under = 0;  // columns along the bridge's axis with 1.5 m or more of free height under the deck
    for (double y = -9.5; y < 10; y += 1.0) {
      const auto c = w.crossings(Vector3d(w.box().min().x() + 5.0, y, 4.9), -Vector3d::UnitZ(), 5.0);
      if (c.size() >= 3 && c[0].entering && !c[1].entering && c[2].range - c[1].range > 1.5) ++under;
    }
    EXPECT_GE(under, 8) << "seed " << seed;
    for (const Vector3d& s : w.surfaceSamples(2.0, 1)) ASSERT_TRUE(w.box().contains(s));
  }
}
