// The embedded indoor worlds, built to the boxes of public benchmark scenes (FALCON's
// simulator, Zhang et al. 2024: office 15 x 30 x 2 m, duplex 20 x 20 x 4 m). Each box is the
// inside of the building: floor, ceiling and outer walls lie on its faces and run past them,
// so every surface left inside the box faces the inside. Everything is a closed box (solid
// interiors); the seed draws the rooms, doors and furniture.
#include <algorithm>
#include <cmath>
#include <random>

#include "scene_parts.hpp"
#include "world_impl.hpp"

namespace sim_world {

namespace {

using Box = Eigen::AlignedBox3d;
using V3 = Eigen::Vector3d;

constexpr double kWall = 0.1;        // m, partition thickness
constexpr double kShell = 0.3;       // m, thickness of floor, ceiling and outer walls
constexpr double kDoorWidth = 1.4;   // m, a door's opening
constexpr double kDoorHeight = 1.8;  // m, under the lintel (per storey, from its floor)
constexpr double kHomeClear = 1.5;   // m, nothing stands this close to home
constexpr double kDoorClear = 0.6;   // m, no partition meets a wall this close to its door

/// The seeded random source and the growing mesh of one building.
class Building : public SeededDraws {
 public:
  Building(unsigned seed, const Box& inside, const Eigen::Vector2d& home) : SeededDraws(seed), inside_(inside), home_(home) {
    const double x0 = inside.min().x(), y0 = inside.min().y(), x1 = inside.max().x(), y1 = inside.max().y();
    const double z0 = inside.min().z(), z1 = inside.max().z(), s = kShell;
    add(box(x0 - s, y0 - s, z0 - s, x1 + s, y1 + s, z0));  // floor
    add(box(x0 - s, y0 - s, z1, x1 + s, y1 + s, z1 + s));  // ceiling
    add(box(x0 - s, y0 - s, z0, x0, y1 + s, z1));          // outer walls
    add(box(x1, y0 - s, z0, x1 + s, y1 + s, z1));
    add(box(x0, y0 - s, z0, x1, y0, z1));
    add(box(x0, y1, z0, x1, y1 + s, z1));
  }

  void add(const Box& b) { mesh_.append(makeBox(b)); }

  /// A partition along x (at y = `at`) or along y (at x = `at`) from `from` to `to`, storey
  /// [z0, z1], with a door at a seeded place (`door`) and no wall over the `openings`.
  void partition(bool along_x, double at, double from, double to, double z0, double z1, bool door,
                 std::vector<std::pair<double, double>> openings = {}) {
    if (door && to - from > kDoorWidth + 1.0) {
      const double a = uniform(from + 0.5, to - 0.5 - kDoorWidth), b = a + kDoorWidth;
      openings.push_back({a, b});
      wall(along_x, at, a, b, z0 + kDoorHeight, z1);  // the lintel
      // Furniture keeps 1 m clear on both sides of the door.
      doors_.push_back(along_x ? box(a, at - 1.0, z0, b, at + 1.0, z1) : box(at - 1.0, a, z0, at + 1.0, b, z1));
      openings_.push_back(footprint(along_x, at, a, b, z0));
    }
    std::sort(openings.begin(), openings.end());
    double start = from;
    for (const auto& [a, b] : openings) {
      if (a > start) wall(along_x, at, start, std::min(a, to), z0, z1);
      start = std::max(start, b);
    }
    if (start < to) wall(along_x, at, start, to, z0, z1);
  }

  /// Furniture of a room [x0, x1] x [y0, y1] on the storey from z0: desks (a top on four legs,
  /// free space under it) and a tall cabinet, against its walls, clear of home.
  void furnish(double x0, double y0, double x1, double y1, double z0) {
    const int desks = uniformInt(1, 3);
    for (int i = 0; i < desks + 1; ++i) {
      const bool cabinet = i == desks;
      const double w = cabinet ? 1.0 : uniform(1.2, 1.6), d = cabinet ? 0.5 : uniform(0.6, 0.8);
      if (x1 - x0 < w + 1.0 || y1 - y0 < w + 1.0) return;
      // Against one of the four walls, facing in.
      const int side = uniformInt(0, 3);
      const bool along_x = side < 2;
      const double t = along_x ? uniform(x0 + 0.3, x1 - 0.3 - w) : uniform(y0 + 0.3, y1 - 0.3 - w);
      const double n0 = side == 0 ? y0 + kWall : side == 1 ? y1 - kWall - d : side == 2 ? x0 + kWall : x1 - kWall - d;
      const Box foot = along_x ? box(t, n0, z0, t + w, n0 + d, z0) : box(n0, t, z0, n0 + d, t + w, z0);
      if (blocks(foot, z0)) continue;
      if (cabinet) {
        add(box(foot.min().x(), foot.min().y(), z0, foot.max().x(), foot.max().y(), z0 + 1.8));
      } else {
        desk(foot, z0);
      }
    }
  }

  /// Whether a partition (as partition() takes it) would meet another wall within kDoorClear
  /// of that wall's door, narrowing or closing it.
  bool narrowsADoor(bool along_x, double at, double from, double to, double z0) const {
    Box f = footprint(along_x, at, from, to, z0);
    f.min() -= V3(kDoorClear, kDoorClear, 0);
    f.max() += V3(kDoorClear, kDoorClear, 0);
    return std::any_of(openings_.begin(), openings_.end(), [&](const Box& o) { return o.intersects(f); });
  }

  ProceduralScene finish(double home_z) {
    return {std::move(mesh_), inside_, V3(home_.x(), home_.y(), home_z)};
  }

 private:
  /// A wall's footprint over [a, b] along its length, half a storey up from z0.
  static Box footprint(bool along_x, double at, double a, double b, double z0) {
    const double h = kWall / 2, z = z0 + 0.5;
    return along_x ? box(a, at - h, z, b, at + h, z) : box(at - h, a, z, at + h, b, z);
  }
  void wall(bool along_x, double at, double a, double b, double z0, double z1) {
    const double h = kWall / 2;
    add(along_x ? box(a, at - h, z0, b, at + h, z1) : box(at - h, a, z0, at + h, b, z1));
  }
  void desk(const Box& foot, double z0) {
    constexpr double kTop = 0.75, kLeg = 0.06;
    add(box(foot.min().x(), foot.min().y(), z0 + kTop - 0.04, foot.max().x(), foot.max().y(), z0 + kTop));
    for (double x : {foot.min().x(), foot.max().x() - kLeg})
      for (double y : {foot.min().y(), foot.max().y() - kLeg}) add(box(x, y, z0, x + kLeg, y + kLeg, z0 + kTop - 0.04));
  }

 public:
  /// Whether furniture of this footprint on the storey from z0 would stand near home or in
  /// front of a door.
  bool blocks(const Box& foot, double z0) const {
    const Box in_storey(V3(foot.min().x(), foot.min().y(), z0 + 0.5), V3(foot.max().x(), foot.max().y(), z0 + 0.5));
    for (const Box& d : doors_)
      if (d.intersects(in_storey)) return true;
    if (z0 > inside_.min().z() + 0.5) return false;  // another storey than home's
    const double dx = std::max({foot.min().x() - home_.x(), 0.0, home_.x() - foot.max().x()});
    const double dy = std::max({foot.min().y() - home_.y(), 0.0, home_.y() - foot.max().y()});
    return std::hypot(dx, dy) < kHomeClear;
  }

 private:

  Box inside_;
  Eigen::Vector2d home_;
  std::vector<Box> doors_;     ///< the space in front of each door, both sides
  std::vector<Box> openings_;  ///< each door's opening, in its wall
  TriangleMesh mesh_;
};

/// Split [from, to] into rooms of these widths drawn in turn, the last one taking the rest.
std::vector<double> roomBounds(Building& b, double from, double to) {
  std::vector<double> bounds = {from};
  while (to - bounds.back() > 7.5) bounds.push_back(bounds.back() + b.uniform(4.0, 7.5));
  bounds.push_back(to);
  return bounds;
}

/// A room grid: BSP splits of [x0, x1] x [y0, y1] down to rooms of `min_room` m at least,
/// each split a partition with a door; no partition over `keep_open` (an atrium), nor nearer
/// home than kHomeClear.
void splitRooms(Building& b, double x0, double y0, double x1, double y1, double z0, double z1, double min_room,
                const Box& keep_open, const Eigen::Vector2d& home, int depth) {
  const bool along_x = (y1 - y0) > (x1 - x0);  // the wall runs across the longer side
  const double lo = along_x ? y0 : x0, hi = along_x ? y1 : x1;
  if (depth == 0 || hi - lo < 2 * min_room) {
    b.furnish(x0, y0, x1, y1, z0);
    return;
  }
  // A place for the wall clear of home and of the doors of the walls it meets; none: a leaf.
  constexpr int kTries = 8;
  const double home_at = along_x ? home.y() : home.x(), from = along_x ? x0 : y0, to = along_x ? x1 : y1;
  double at = 0.0;
  int tries = 0;
  for (; tries < kTries; ++tries) {
    at = b.uniform(lo + min_room, hi - min_room);
    if (std::abs(at - home_at) < kHomeClear) at = home_at + (at < home_at ? -kHomeClear : kHomeClear);
    if (!b.narrowsADoor(along_x, at, from, to, z0)) break;
  }
  if (tries == kTries) {
    b.furnish(x0, y0, x1, y1, z0);
    return;
  }
  std::vector<std::pair<double, double>> openings;
  const double k0 = along_x ? keep_open.min().y() : keep_open.min().x(), k1 = along_x ? keep_open.max().y() : keep_open.max().x();
  if (at > k0 - kWall && at < k1 + kWall) {
    openings.push_back(along_x ? std::pair(keep_open.min().x(), keep_open.max().x())
                               : std::pair(keep_open.min().y(), keep_open.max().y()));
  }
  b.partition(along_x, at, from, to, z0, z1, true, openings);
  if (along_x) {
    splitRooms(b, x0, y0, x1, at, z0, z1, min_room, keep_open, home, depth - 1);
    splitRooms(b, x0, at, x1, y1, z0, z1, min_room, keep_open, home, depth - 1);
  } else {
    splitRooms(b, x0, y0, at, y1, z0, z1, min_room, keep_open, home, depth - 1);
    splitRooms(b, at, y0, x1, y1, z0, z1, min_room, keep_open, home, depth - 1);
  }
}

}  // namespace

ProceduralScene indoorOffice(unsigned seed) {
  // FALCON's office box: 15 x 30 x 2 m. A corridor 3 m wide along y, rooms off both sides.
  constexpr double kW = 15.0, kL = 30.0, kH = 2.0, kCorridor0 = 6.0, kCorridor1 = 9.0;
  const Eigen::Vector2d home(0.5 * (kCorridor0 + kCorridor1), 1.5);
  Building b(seed, box(0, 0, 0, kW, kL, kH), home);
  for (const auto& [wall_x, x0, x1] : {std::tuple(kCorridor0, 0.0, kCorridor0), std::tuple(kCorridor1, kCorridor1, kW)}) {
    const std::vector<double> rooms = roomBounds(b, 0.0, kL);
    for (std::size_t i = 0; i + 1 < rooms.size(); ++i) {
      b.partition(false, wall_x, rooms[i], rooms[i + 1], 0.0, kH, true);  // to the corridor, a door each
      if (i > 0) b.partition(true, rooms[i], x0, x1, 0.0, kH, false);     // between rooms, closed
      b.furnish(x0, rooms[i], x1, rooms[i + 1], 0.0);
    }
  }
  // Plants along the corridor: cylinders against its walls, clear of home.
  for (int i = 0, n = b.uniformInt(2, 4); i < n; ++i) {
    const double y = b.uniform(5.0, kL - 1.0), x = b.uniformInt(0, 1) ? kCorridor0 + 0.35 : kCorridor1 - 0.35;
    const Box plant(V3(x - 0.25, y - 0.25, 0.0), V3(x + 0.25, y + 0.25, 1.2));
    if (!b.blocks(plant, 0.0)) b.add(plant);
  }
  return b.finish(0.0);
}

ProceduralScene indoorDuplex(unsigned seed) {
  // FALCON's duplex box: 20 x 20 x 4 m, two storeys of 1.9 m over a 0.2 m slab, joined by an
  // atrium (a void in the slab, 4 x 5 m) that the vehicle climbs through.
  constexpr double kSide = 20.0, kH = 4.0, kSlab0 = 1.9, kSlab1 = 2.1;
  const Eigen::Vector2d home(2.0, 2.0);
  Building b(seed, box(0, 0, 0, kSide, kSide, kH), home);
  const double ax = b.uniform(6.0, 10.0), ay = b.uniform(6.0, 9.0);
  const Box atrium = box(ax, ay, kSlab0, ax + 4.0, ay + 5.0, kSlab1);
  // The slab around the atrium, in four pieces.
  b.add(box(0, 0, kSlab0, kSide, atrium.min().y(), kSlab1));
  b.add(box(0, atrium.max().y(), kSlab0, kSide, kSide, kSlab1));
  b.add(box(0, atrium.min().y(), kSlab0, atrium.min().x(), atrium.max().y(), kSlab1));
  b.add(box(atrium.max().x(), atrium.min().y(), kSlab0, kSide, atrium.max().y(), kSlab1));
  // A railing round the void on the upper storey, open on one side.
  const int open_side = b.uniformInt(0, 3);
  for (int side = 0; side < 4; ++side) {
    if (side == open_side) continue;
    const double x0 = atrium.min().x(), y0 = atrium.min().y(), x1 = atrium.max().x(), y1 = atrium.max().y();
    const double t = 0.05;
    const Box rail[4] = {box(x0, y0 - t, kSlab1 + 0.9, x1, y0, kSlab1 + 1.0), box(x0, y1, kSlab1 + 0.9, x1, y1 + t, kSlab1 + 1.0),
                         box(x0 - t, y0, kSlab1 + 0.9, x0, y1, kSlab1 + 1.0), box(x1, y0, kSlab1 + 0.9, x1 + t, y1, kSlab1 + 1.0)};
    b.add(rail[side]);
  }
  const Box open(atrium.min() - V3(0.5, 0.5, 0), atrium.max() + V3(0.5, 0.5, 0));
  splitRooms(b, 0, 0, kSide, kSide, 0.0, kSlab0, 4.0, open, home, 3);
  splitRooms(b, 0, 0, kSide, kSide, kSlab1, kH, 4.0, open, Eigen::Vector2d(-10, -10), 3);
  return b.finish(0.0);
}

}  // namespace sim_world
