// The two scenes of FUEL's benchmark (Zhou et al., RA-L 2021, Table II), built procedurally
// at their boxes' size: a bridge in 10 x 20 x 5 m and a large maze in 20 x 80 x 3 m. Their
// homes lie in a corner, clear of the structure; geometry that would face the box walls runs
// past them, so every surface left inside the box can be seen from inside it.
#include <random>
#include <vector>

#include "sim_world/maze.hpp"
#include "scene_parts.hpp"
#include "world_impl.hpp"

namespace sim_world {

namespace {

using Box = Eigen::AlignedBox3d;
using V3 = Eigen::Vector3d;

}  // namespace

ProceduralScene fuelBridge(unsigned seed) {
  SeededDraws draws(seed);
  ProceduralScene s;
  s.box = box(-5, -10, 0, 5, 10, 5);
  s.home = V3(-3.5, -8.5, 0.0);
  s.mesh.append(makeHeightfield(-5, -10, 5, 10, 4, 4, [](double, double) { return 0.0; }));
  // The deck runs along y past both box ends, on a parapet each side.
  const double xc = draws.uniform(-0.8, 0.8), half = draws.uniform(1.25, 1.75), deck_z = draws.uniform(2.3, 2.8);
  const double y_out = 10.5;
  s.mesh.append(makeBox(box(xc - half, -y_out, deck_z, xc + half, y_out, deck_z + 0.3)));
  for (double side : {-1.0, 1.0}) {
    const double x = xc + side * (half - 0.075);
    s.mesh.append(makeBox(box(x - 0.075, -y_out, deck_z + 0.3, x + 0.075, y_out, deck_z + 1.1)));
  }
  // Piers: two columns under the deck's edges and a cap beam between them, so that the
  // vehicle can fly between the columns below the beam.
  const int piers = draws.uniformInt(2, 3);
  std::vector<Eigen::Vector2d> taken{s.home.head<2>()};  // footprints kept apart, with their radii
  std::vector<double> radius{2.5};
  for (int i = 0; i < piers; ++i) {
    const double y = -10.0 + 20.0 * (i + 0.5) / piers + draws.uniform(-1.0, 1.0);
    for (double side : {-1.0, 1.0}) {
      const V3 base(xc + side * (half - 0.35), y, 0.0);
      s.mesh.append(makeCylinder(base, V3::UnitZ(), 0.25, deck_z - 0.5, 12));
      taken.push_back(base.head<2>());
      radius.push_back(0.25);
    }
    s.mesh.append(makeBox(box(xc - half, y - 0.3, deck_z - 0.5, xc + half, y + 0.3, deck_z)));
  }
  // Crates on the ground beside and under the bridge, apart from each other, the columns and home.
  for (int placed = 0, attempt = 0; placed < 6 && attempt < 200; ++attempt) {
    const V3 size(draws.uniform(0.5, 1.4), draws.uniform(0.5, 1.4), draws.uniform(0.4, 1.5));
    const Eigen::Vector2d c(draws.uniform(-4.3, 4.3), draws.uniform(-9.3, 9.3));
    const double r = size.head<2>().norm() / 2;
    bool clear = true;
    for (std::size_t k = 0; k < taken.size() && clear; ++k) clear = (c - taken[k]).norm() > r + radius[k] + 0.5;
    if (!clear) continue;
    s.mesh.append(makeBox(box(c.x() - size.x() / 2, c.y() - size.y() / 2, 0, c.x() + size.x() / 2,
                              c.y() + size.y() / 2, size.z())));
    taken.push_back(c);
    radius.push_back(r);
    ++placed;
  }
  return s;
}

ProceduralScene fuelMaze(unsigned seed) {
  // FUEL's Large Maze box, walls to the top. The paper gives only the box: corridors of 4 m
  // or more (4 x 19 cells of 4.85 x 4.0 m) and a quarter of the inner walls opened make a
  // maze whose full view needs a flight of the paper's order (FUEL flew 280 m).
  MazeParams p;
  p.seed = seed;
  Maze m = makeMaze(p);
  return {std::move(m.mesh), m.box, m.home};
}

}  // namespace sim_world
