#pragma once
// A procedural maze of walls on a flat floor, the indoor scene of the exploration benchmarks
// (FUEL's Large Maze, 20 x 80 x 3 m; FALCON's maze, 34.6 x 34.6 x 2 m).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim_world/mesh.hpp"

namespace sim_world {

/// The maze's box, walls and corridors (the defaults: fuel_maze's). The box is split into a grid of equal cells, as many
/// as fit corridors of at least corridor_width_m between walls of wall_thickness_m; a
/// randomised depth-first search opens a spanning tree of passages between neighbouring
/// cells (a perfect maze: one way between any two cells), then loop_share of the walls left
/// inside are opened too, so that a tour has more than one way round.
struct MazeParams {
  Eigen::AlignedBox3d box{Eigen::Vector3d(-10, -40, 0), Eigen::Vector3d(10, 40, 3)};  ///< m; floor at min z
  /// Walls rise this high above the floor, m; at the box height or more they run past the top,
  /// and the vehicle cannot fly over them.
  double wall_height_m = 3.0;
  double corridor_width_m = 4.0;  ///< free width of a corridor at least, m
  double wall_thickness_m = 0.2;  ///< m
  double loop_share = 0.25;       ///< share of the inner walls left by the search that are opened, [0, 1]
  unsigned seed = 1;              ///< draws the passages
};

/// The maze's geometry and where a mission starts in it.
struct Maze {
  TriangleMesh mesh;  ///< floor, outer walls (outside the box, their inner faces on its sides), inner walls
  Eigen::AlignedBox3d box;
  Eigen::Vector3d home;  ///< centre of the corner cell at the box's minimum x and y, on the floor
  Eigen::Vector2i cells = Eigen::Vector2i::Zero();  ///< grid cells along x and y
  double cell_size_x_m = 0.0, cell_size_y_m = 0.0;  ///< free width of a cell along x and y, m
};

/// Throws std::invalid_argument naming the field when the box is empty, a size is not > 0,
/// loop_share leaves [0, 1], or the box is too small for one corridor.
Maze makeMaze(const MazeParams& params);

}  // namespace sim_world
