#include "sim_world/maze.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace sim_world {

namespace {

void requirePositive(double v, const char* field) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string("sim_world::MazeParams: ") + field + " must be > 0, got " + std::to_string(v));
}

/// The walls between the cells of an nx x ny grid: east[i][j] closes cell (i, j) from (i+1, j),
/// north[i][j] from (i, j+1).
struct Walls {
  std::vector<std::vector<bool>> east, north;
};

/// A perfect maze by randomised depth-first search from cell (0, 0), then `loop_share` of
/// the walls still closed opened at random.
Walls carve(int nx, int ny, double loop_share, std::mt19937& rng) {
  Walls w{std::vector<std::vector<bool>>(nx, std::vector<bool>(ny, true)),
          std::vector<std::vector<bool>>(nx, std::vector<bool>(ny, true))};
  std::vector<std::vector<bool>> seen(nx, std::vector<bool>(ny, false));
  std::vector<Eigen::Vector2i> stack{{0, 0}};
  seen[0][0] = true;
  while (!stack.empty()) {
    const Eigen::Vector2i c = stack.back();
    std::vector<Eigen::Vector2i> next;
    for (const Eigen::Vector2i& d : {Eigen::Vector2i(1, 0), Eigen::Vector2i(-1, 0), Eigen::Vector2i(0, 1), Eigen::Vector2i(0, -1)}) {
      const Eigen::Vector2i n = c + d;
      if (n.x() >= 0 && n.y() >= 0 && n.x() < nx && n.y() < ny && !seen[n.x()][n.y()]) next.push_back(n);
    }
    if (next.empty()) {
      stack.pop_back();
      continue;
    }
    const Eigen::Vector2i n = next[std::uniform_int_distribution<std::size_t>(0, next.size() - 1)(rng)];
    const Eigen::Vector2i lo = c.cwiseMin(n);
    (n.x() != c.x() ? w.east : w.north)[lo.x()][lo.y()] = false;
    seen[n.x()][n.y()] = true;
    stack.push_back(n);
  }
  std::vector<std::pair<bool, Eigen::Vector2i>> closed;  // (east?, cell)
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      if (i + 1 < nx && w.east[i][j]) closed.push_back({true, {i, j}});
      if (j + 1 < ny && w.north[i][j]) closed.push_back({false, {i, j}});
    }
  std::shuffle(closed.begin(), closed.end(), rng);
  const auto opened = static_cast<std::size_t>(std::floor(loop_share * double(closed.size())));
  for (std::size_t k = 0; k < opened; ++k) {
    const auto& [east, c] = closed[k];
    (east ? w.east : w.north)[c.x()][c.y()] = false;
  }
  return w;
}

}  // namespace

Maze makeMaze(const MazeParams& p) {
  if (p.box.isEmpty() || !(p.box.sizes().array() > 0.0).all())
    throw std::invalid_argument("sim_world::MazeParams: box must have a positive size along every axis");
  requirePositive(p.wall_height_m, "wall_height_m");
  requirePositive(p.corridor_width_m, "corridor_width_m");
  requirePositive(p.wall_thickness_m, "wall_thickness_m");
  if (!(p.loop_share >= 0.0 && p.loop_share <= 1.0))
    throw std::invalid_argument("sim_world::MazeParams: loop_share must be in [0, 1], got " + std::to_string(p.loop_share));
  const double t = p.wall_thickness_m;
  const Eigen::Vector3d lo = p.box.min(), hi = p.box.max(), size = p.box.sizes();
  const int nx = int(std::floor((size.x() + t) / (p.corridor_width_m + t)));
  const int ny = int(std::floor((size.y() + t) / (p.corridor_width_m + t)));
  if (nx < 1 || ny < 1)
    throw std::invalid_argument("sim_world::MazeParams: a box of " + std::to_string(size.x()) + " x " +
                                std::to_string(size.y()) + " m holds no corridor of corridor_width_m " +
                                std::to_string(p.corridor_width_m));
  Maze m;
  m.box = p.box;
  m.cells = {nx, ny};
  m.cell_size_x_m = (size.x() - (nx - 1) * t) / nx;
  m.cell_size_y_m = (size.y() - (ny - 1) * t) / ny;
  const double cx = m.cell_size_x_m, cy = m.cell_size_y_m;
  // Walls as tall as the box run past its top: no face of theirs is left up there unseen.
  const double z0 = lo.z(), z1 = p.wall_height_m >= size.z() ? hi.z() + 0.5 : lo.z() + p.wall_height_m;
  const auto x0 = [&](int i) { return lo.x() + i * (cx + t); };  // cell i's first x
  const auto y0 = [&](int j) { return lo.y() + j * (cy + t); };
  const auto wall = [&](double ax, double ay, double bx, double by) {
    m.mesh.append(makeBox(Eigen::AlignedBox3d(Eigen::Vector3d(ax, ay, z0), Eigen::Vector3d(bx, by, z1))));
  };

  m.mesh.append(makeHeightfield(lo.x() - t, lo.y() - t, hi.x() + t, hi.y() + t, 8, 8,
                                [&](double, double) { return lo.z(); }));
  wall(lo.x() - t, lo.y() - t, lo.x(), hi.y() + t);  // outer walls, outside the box
  wall(hi.x(), lo.y() - t, hi.x() + t, hi.y() + t);
  wall(lo.x(), lo.y() - t, hi.x(), lo.y());
  wall(lo.x(), hi.y(), hi.x(), hi.y() + t);
  std::mt19937 rng(p.seed);
  const Walls w = carve(nx, ny, p.loop_share, rng);
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      if (i + 1 < nx && w.east[i][j]) wall(x0(i) + cx, y0(j), x0(i + 1), y0(j) + cy);
      if (j + 1 < ny && w.north[i][j]) wall(x0(i), y0(j) + cy, x0(i) + cx, y0(j + 1));
      if (i + 1 < nx && j + 1 < ny) wall(x0(i) + cx, y0(j) + cy, x0(i + 1), y0(j + 1));  // post at the corner
    }
  }
  m.home = Eigen::Vector3d(x0(0) + cx / 2, y0(0) + cy / 2, lo.z());
  return m;
}

}  // namespace sim_world
