// The five outdoor worlds of catalog() (the indoor ones: indoor_scenes.cpp; FUEL's scenes: fuel_scenes.cpp). Each fills the box [-32, 32] x [-32, 32] x [0, 32] m,
// keeps a column of kHomeClear m radius around the home corner (-28, -28) free for take-off,
// stays below kCeiling so a vehicle can fly over everything, and draws sizes and placements
// from the seed. Geometry that would face the box walls runs past them, so every surface left
// inside the box can be seen from inside it.
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "sim_world/catalog.hpp"
#include "scene_parts.hpp"
#include "world_impl.hpp"

namespace sim_world {

namespace {

constexpr double kHalf = 32.0;       // m, half the box's horizontal side
constexpr double kHeight = 32.0;     // m, box height
constexpr double kCeiling = 27.0;    // m, nothing is built higher
constexpr double kHomeClear = 6.0;   // m, free radius around home
constexpr double kOutside = 34.0;    // m, where geometry meant to run past the box walls ends
const Eigen::Vector2d kHomeXY(-kHalf + 4.0, -kHalf + 4.0);

using Box = Eigen::AlignedBox3d;
using V3 = Eigen::Vector3d;

/// Horizontal distance from home to a footprint (the xy part of a box).
double homeDistance(const Box& b) {
  const double dx = std::max({b.min().x() - kHomeXY.x(), 0.0, kHomeXY.x() - b.max().x()});
  const double dy = std::max({b.min().y() - kHomeXY.y(), 0.0, kHomeXY.y() - b.max().y()});
  return std::hypot(dx, dy);
}

/// The seeded random source and the growing mesh of one world.
class Builder : public SeededDraws {
 public:
  explicit Builder(unsigned seed) : SeededDraws(seed) {}

  void add(const TriangleMesh& m) { mesh_.append(m); }
  void addBox(const Box& b) { add(makeBox(b)); }
  void addTerrain(const std::function<double(double, double)>& height, int cells) {
    add(makeHeightfield(-kHalf, -kHalf, kHalf, kHalf, cells, cells, height));
  }

  ProceduralScene finish(const std::function<double(double, double)>& ground) {
    ProceduralScene s;
    s.mesh = std::move(mesh_);
    s.box = box(-kHalf, -kHalf, 0.0, kHalf, kHalf, kHeight);
    s.home = V3(kHomeXY.x(), kHomeXY.y(), ground(kHomeXY.x(), kHomeXY.y()));
    return s;
  }

 private:
  TriangleMesh mesh_;
};

double flat(double, double) { return 0.0; }

// ---- urban block --------------------------------------------------------------------------

/// One city block's buildings in local coordinates (footprint [-7, 7]^2), by type.
std::vector<Box> urbanBlock(int type, Builder& b) {
  std::vector<Box> out;
  const double h = b.uniform(8.0, 16.0);
  switch (type) {
    case 0: {  // courtyard building with a gateway through the south wing
      out = {box(-7, 3, 0, 7, 7, h), box(-7, -3, 0, -3, 3, h), box(3, -3, 0, 7, 3, h),
             box(-7, -7, 0, -1.5, -3, h), box(1.5, -7, 0, 7, -3, h), box(-1.5, -7, 4, 1.5, -3, h)};
      break;
    }
    case 1: {  // two towers over a narrow alley, maybe a skybridge across it
      const double w = b.uniform(2.0, 3.0);
      out = {box(-7, -7, 0, -w / 2, 7, b.uniform(14.0, 24.0)),
             box(w / 2, -7, 0, 7, 7, b.uniform(10.0, 22.0))};
      if (b.chance(0.6)) out.push_back(box(-w / 2, -1, 8, w / 2, 1, 9.5));
      break;
    }
    case 2: {  // arcade: upper floors over a colonnade 3 m deep, 4 m high
      out = {box(-7, -4, 0, 7, 7, h), box(-7, -7, 4, 7, -4, h)};
      for (int i = 0; i < 5; ++i) {
        const double x = -6.5 + 3.25 * i;
        out.push_back(box(x - 0.3, -6.8, 0, x + 0.3, -6.2, 4));
      }
      break;
    }
    default: {  // L-shaped, stepped, with a cantilevered upper floor and a rooftop penthouse
      const double h2 = b.uniform(5.0, 10.0);
      out = {box(-7, -7, 0, 7, -1, h), box(-7, -1, 0, -1, 7, h2), box(-1, -1, 3.5, 3, 3, h2),
             box(-5, -6, h, 0, -2, h + 3)};
      break;
    }
  }
  return out;
}

ProceduralScene urban(unsigned seed) {
  Builder b(seed);
  b.addTerrain(flat, 16);
  const double centres[3] = {-18.0, 0.0, 18.0};
  int type = b.uniformInt(0, 3);
  for (double cx : centres) {
    for (double cy : centres) {
      const Eigen::Vector2d c(cx, cy);
      if (homeDistance(box(cx - 7, cy - 7, 0, cx + 7, cy + 7, 1)) < kHomeClear) continue;  // plaza
      const int turns = b.uniformInt(0, 3);
      for (const Box& local : urbanBlock(type, b)) b.addBox(placeInBlock(local, c, turns));
      type = (type + b.uniformInt(1, 3)) % 4;
    }
  }
  return b.finish(flat);
}

// ---- bridge over a valley -----------------------------------------------------------------

ProceduralScene bridge(unsigned seed) {
  Builder b(seed);
  const double rim = b.uniform(9.0, 12.0), phase = b.uniform(0.0, 2 * M_PI);
  const double wobble = b.uniform(0.0, 2 * M_PI);
  auto ground = [=](double x, double y) {
    const double xm = std::abs(x - 3.0 * std::sin(0.08 * y + phase));  // a meandering river
    const double s = std::clamp((xm - 6.0) / 16.0, 0.0, 1.0);
    return 1.0 + rim * s * s * (3 - 2 * s) + 0.5 * std::sin(0.2 * y + wobble) * std::cos(0.15 * x);
  };
  b.addTerrain(ground, 64);
  const double yd = b.uniform(-8.0, 8.0), deck_z = rim + 3.0;
  b.addBox(box(-kOutside, yd - 3, deck_z, kOutside, yd + 3, deck_z + 1.2));  // deck
  for (double side : {-1.0, 1.0}) {                                          // parapets
    const double y = yd + side * 2.9;
    b.addBox(box(-kOutside, y - 0.1, deck_z + 1.2, kOutside, y + 0.1, deck_z + 2.2));
    const double x_in = side * 20.0, x_out = side * kOutside;
    b.addBox(box(std::min(x_in, x_out), yd - 3, 0, std::max(x_in, x_out), yd + 3, deck_z));  // abutment
  }
  const int piers = b.uniformInt(2, 4);
  for (int i = 0; i < piers; ++i) {  // twin columns under a cap beam: a gap between them
    const double x = -15.0 + 30.0 * (i + 0.5) / piers;
    for (double side : {-1.8, 1.8})
      b.add(makeCylinder(V3(x, yd + side, 0.0), V3::UnitZ(), 0.8, deck_z - 1.0, 16));
    b.addBox(box(x - 1.0, yd - 3.0, deck_z - 1.2, x + 1.0, yd + 3.0, deck_z));
  }
  for (int i = 0; i < 6; ++i) {  // boulders on the valley floor
    const double y = b.uniform(-28.0, 28.0), x = 3.0 * std::sin(0.08 * y + phase) + b.uniform(-7, 7);
    const V3 r(b.uniform(0.6, 1.6), b.uniform(0.6, 1.6), b.uniform(0.5, 1.2));
    b.add(makeEllipsoid(V3(x, y, ground(x, y) + 0.3 * r.z()), r, 1));
  }
  return b.finish(ground);
}

// ---- forest on rolling terrain ------------------------------------------------------------

ProceduralScene forest(unsigned seed) {
  Builder b(seed);
  const double p1 = b.uniform(0, 2 * M_PI), p2 = b.uniform(0, 2 * M_PI), p3 = b.uniform(0, 2 * M_PI);
  auto ground = [=](double x, double y) {
    return 3.0 + 1.2 * std::sin(0.11 * x + p1) + 1.0 * std::sin(0.09 * y + p2) +
           0.6 * std::sin(0.23 * (x + y) + p3);
  };
  b.addTerrain(ground, 64);
  std::vector<Eigen::Vector2d> trunks;
  for (int attempt = 0; attempt < 600 && trunks.size() < 70; ++attempt) {
    const Eigen::Vector2d p(b.uniform(-29, 29), b.uniform(-29, 29));
    if ((p - kHomeXY).norm() < kHomeClear + 3.5) continue;  // canopies reach 3.5 m out
    if (std::any_of(trunks.begin(), trunks.end(), [&](const auto& q) { return (p - q).norm() < 4.0; }))
      continue;
    trunks.push_back(p);
    const double z0 = ground(p.x(), p.y()), height = b.uniform(4.0, 9.0);
    const double radius = b.uniform(0.15, 0.35);
    b.add(makeCylinder(V3(p.x(), p.y(), z0 - 0.5), V3::UnitZ(), radius, height + 0.5, 8));
    if (b.chance(0.4)) {  // conifer
      b.add(makeCone(V3(p.x(), p.y(), z0 + 0.35 * height), b.uniform(1.4, 2.4), 0.75 * height + 1.5, 10));
    } else {  // broadleaf crown
      const double r = b.uniform(2.0, 3.5);
      b.add(makeEllipsoid(V3(p.x(), p.y(), z0 + height), V3(r, r * b.uniform(0.8, 1.0), b.uniform(1.5, 2.5)), 1));
    }
  }
  for (int i = 0; i < 3; ++i) {  // fallen logs: a gap under each
    const Eigen::Vector2d p(b.uniform(-24, 24), b.uniform(-10, 24));
    const double yaw = b.uniform(0, M_PI), len = b.uniform(4.0, 6.0);
    const V3 axis(std::cos(yaw), std::sin(yaw), 0.0);
    const V3 start = V3(p.x(), p.y(), 0.0) - 0.5 * len * axis;
    const double z = std::max(ground(start.x(), start.y()), ground(start.x() + len * axis.x(), start.y() + len * axis.y()));
    b.add(makeCylinder(V3(start.x(), start.y(), z + 0.4), axis, 0.3, len, 10));
  }
  return b.finish(ground);
}

// ---- industrial site ----------------------------------------------------------------------

ProceduralScene industrial(unsigned seed) {
  Builder b(seed);
  b.addTerrain(flat, 16);
  // Hall with a loading canopy on columns.
  const double hall_h = b.uniform(7.0, 10.0);
  b.addBox(box(4, 8, 0, 26, 22, hall_h));
  b.addBox(box(4, 3.5, 5.0, 26, 8, 5.4));
  for (int i = 0; i < 5; ++i) b.add(makeCylinder(V3(5.0 + 5.0 * i, 4.0, 0.0), V3::UnitZ(), 0.2, 5.0, 8));
  // Storage tanks with conical roofs.
  std::vector<std::pair<Eigen::Vector2d, double>> tanks;
  for (int attempt = 0; attempt < 200 && tanks.size() < 3; ++attempt) {
    const double r = b.uniform(3.0, 4.5);
    const Eigen::Vector2d c(b.uniform(-27 + r, -4 - r), b.uniform(6 + r, 28 - r));
    if (std::any_of(tanks.begin(), tanks.end(),
                    [&](const auto& t) { return (c - t.first).norm() < r + t.second + 2.0; }))
      continue;
    tanks.emplace_back(c, r);
    const double h = b.uniform(6.0, 11.0);
    b.add(makeCylinder(V3(c.x(), c.y(), 0.0), V3::UnitZ(), r, h, 24));
    b.add(makeCone(V3(c.x(), c.y(), h), r + 0.2, 1.2, 24));
  }
  // Pipe rack: portal frames every 6 m, pipes on two tiers.
  const double y0 = b.uniform(-6.0, -2.0);
  for (double x = -24.0; x <= 24.0; x += 6.0) {
    for (double y : {y0, y0 + 4.0}) b.addBox(box(x - 0.2, y - 0.2, 0, x + 0.2, y + 0.2, 7.0));
    for (double z : {4.0, 7.0}) b.addBox(box(x - 0.15, y0 - 0.2, z - 0.3, x + 0.15, y0 + 4.2, z));
  }
  const double pipe_r[3] = {0.3, 0.45, 0.25};
  for (int i = 0; i < 3; ++i) {
    b.add(makeCylinder(V3(-25.0, y0 + 0.8 + 1.2 * i, 7.0 + pipe_r[i]), V3::UnitX(), pipe_r[i], 50.0, 12));
  }
  for (int i = 0; i < 2; ++i) b.add(makeCylinder(V3(-25.0, y0 + 1.2 + 1.6 * i, 4.35), V3::UnitX(), 0.35, 50.0, 12));
  // A building under construction, scaffolded on two faces: poles, ledgers and planks.
  const double core_h = b.uniform(10.0, 13.0);
  b.addBox(box(-22, -20, 0, -10, -10, core_h));
  const double top = core_h + 2.0;
  for (double y = -20.0; y <= -10.0; y += 2.0) {
    for (double x : {-23.2, -22.3}) b.addBox(box(x - 0.05, y - 0.05, 0, x + 0.05, y + 0.05, top));
  }
  for (double x = -22.0; x <= -10.0; x += 2.0) {
    for (double y : {-21.2, -20.3}) b.addBox(box(x - 0.05, y - 0.05, 0, x + 0.05, y + 0.05, top));
  }
  for (double z = 2.0; z <= top; z += 2.0) {
    for (double x : {-23.2, -22.3}) b.addBox(box(x - 0.04, -21.2, z - 0.04, x + 0.04, -10, z + 0.04));
    for (double y : {-21.2, -20.3}) b.addBox(box(-23.2, y - 0.04, z - 0.04, -10, y + 0.04, z + 0.04));
  }
  for (double z = 4.0; z < top; z += 4.0) {
    b.addBox(box(-23.25, -21.25, z + 0.04, -22.25, -10, z + 0.08));
    b.addBox(box(-23.25, -21.25, z + 0.04, -10, -20.25, z + 0.08));
  }
  // Lattice tower with bracing and a platform, and a chimney.
  const Eigen::Vector2d t(b.uniform(14.0, 22.0), b.uniform(-24.0, -16.0));
  const double tower_h = 24.0;
  for (double sx : {-1.5, 1.5}) {
    for (double sy : {-1.5, 1.5})
      b.addBox(box(t.x() + sx - 0.15, t.y() + sy - 0.15, 0, t.x() + sx + 0.15, t.y() + sy + 0.15, tower_h));
  }
  for (double z = 4.0; z < tower_h; z += 4.0) {
    for (double s : {-1.5, 1.5}) {
      b.addBox(box(t.x() - 1.5, t.y() + s - 0.08, z - 0.08, t.x() + 1.5, t.y() + s + 0.08, z + 0.08));
      b.addBox(box(t.x() + s - 0.08, t.y() - 1.5, z - 0.08, t.x() + s + 0.08, t.y() + 1.5, z + 0.08));
      const V3 from(t.x() - 1.5, t.y() + s, z - 4.0), to(t.x() + 1.5, t.y() + s, z);
      b.add(makeCylinder(from, to - from, 0.06, (to - from).norm(), 6));
    }
  }
  b.addBox(box(t.x() - 2.2, t.y() - 2.2, tower_h, t.x() + 2.2, t.y() + 2.2, tower_h + 0.3));
  b.add(makeCylinder(V3(t.x(), t.y(), tower_h + 0.3), V3::UnitZ(), 0.1, 2.5, 6));
  b.add(makeCylinder(V3(b.uniform(0.0, 8.0), b.uniform(-24.0, -16.0), 0.0), V3::UnitZ(), 1.3, 22.0, 20));
  return b.finish(flat);
}

// ---- quarry -------------------------------------------------------------------------------

ProceduralScene quarry(unsigned seed) {
  Builder b(seed);
  const double p1 = b.uniform(0, 2 * M_PI), p2 = b.uniform(0, 2 * M_PI);
  auto ground = [=](double x, double y) {
    return 1.0 + 0.4 * std::sin(0.17 * x + p1) * std::sin(0.13 * y + p2);
  };
  b.addTerrain(ground, 48);
  // The massif: 4 m wide columns with a jagged face, running past the box on three sides.
  const double height = b.uniform(16.0, 19.0);
  constexpr int kColumns = 17;  // x from -34 to 34
  const int cave = b.uniformInt(3, 7), overhang = b.uniformInt(10, 12);
  for (int i = 0; i < kColumns; ++i) {
    const double x0 = -kOutside + 4.0 * i, x1 = x0 + 4.0, face = b.uniform(6.0, 8.5);
    if (i == cave || i == cave + 1) {  // cave mouth: 8 m wide, ~4.5 m high, 12 m deep
      b.addBox(box(x0, face, 5.5, x1, face + 12.0, height));
      b.addBox(box(x0, face + 12.0, 0, x1, kOutside, height));
      continue;
    }
    b.addBox(box(x0, face, 0, x1, kOutside, height));
    if (i >= overhang && i < overhang + 3) {
      b.addBox(box(x0, face - 4.0, height - 3.0, x1, face, height));  // overhanging lip
    } else if (i != cave - 1 && i != cave + 2 && b.chance(0.4)) {
      b.addBox(box(x0, face - 5.0, 0, x1, face, b.uniform(5.0, 8.0)));  // lower bench
    }
  }
  for (int placed = 0, attempt = 0; placed < 5 && attempt < 100; ++attempt) {  // rubble piles
    const double r = b.uniform(2.0, 4.0);
    const Eigen::Vector2d c(b.uniform(-26, 26), b.uniform(-24, -2));
    if ((c - kHomeXY).norm() < kHomeClear + r) continue;
    b.add(makeCone(V3(c.x(), c.y(), ground(c.x(), c.y()) - 0.3), r, b.uniform(1.5, 3.0), 14));
    ++placed;
  }
  for (int placed = 0, attempt = 0; placed < 8 && attempt < 100; ++attempt) {  // boulders
    const Eigen::Vector2d c(b.uniform(-28, 28), b.uniform(-26, 3));
    if ((c - kHomeXY).norm() < kHomeClear + 1.5) continue;
    const V3 r(b.uniform(0.5, 1.5), b.uniform(0.5, 1.5), b.uniform(0.4, 1.0));
    b.add(makeEllipsoid(V3(c.x(), c.y(), ground(c.x(), c.y()) + 0.3 * r.z()), r, 1));
    ++placed;
  }
  return b.finish(ground);
}

}  // namespace

ProceduralScene buildProceduralScene(const std::string& name, unsigned seed) {
  if (name == "urban") return urban(seed);
  if (name == "bridge") return bridge(seed);
  if (name == "forest") return forest(seed);
  if (name == "industrial") return industrial(seed);
  if (name == "quarry") return quarry(seed);
  if (name == "office") return indoorOffice(seed);
  if (name == "duplex") return indoorDuplex(seed);
  if (name == "town") return townScene(seed);
  if (name == "fuel_bridge") return fuelBridge(seed);
  if (name == "fuel_maze") return fuelMaze(seed);
  std::ostringstream msg;
  msg << "sim_world: unknown world '" << name << "'; valid names:";
  for (const auto& w : catalog()) msg << ' ' << w.name;
  throw std::invalid_argument(msg.str());
}

}  // namespace sim_world
