// The survey-scale world of catalog(): a town at a forest edge filling the box
// [-256, 256] x [-256, 256] x [0, 48] m, 64 times the paper's footprint. Streets cut the town
// into blocks of 36 m on a 48 m pitch; each block is one of seven kinds (courtyard with a
// gateway, towers with a skybridge, row houses, an arcade, a park with a pavilion, a car park
// under a canopy, a warehouse with a loading roof), turned by quarter turns, so that gaps
// hidden from above (gateways, arcades, canopies, crowns over trunks) recur all over the area.
// North of a ragged edge the forest begins, thin at first, denser beyond. As in the paper-scale
// worlds: a column of kHomeClear m radius around home (min + 4, min + 4) is free, nothing is
// built above kCeiling, and the sizes and places come from the seed.
#include <algorithm>
#include <cmath>
#include <random>

#include "scene_parts.hpp"
#include "world_impl.hpp"

namespace sim_world {

namespace {

constexpr double kHalf = 256.0;     // m, half the box's horizontal side
constexpr double kHeight = 48.0;    // m, box height
constexpr double kCeiling = 42.0;   // m, nothing is built higher
constexpr double kHomeClear = 6.0;  // m, free radius around home
constexpr double kPitch = 48.0;     // m, block centre to block centre (36 m block, 12 m street)
constexpr double kBlockHalf = 18.0; // m, half a block's side

using Box = Eigen::AlignedBox3d;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

/// The seeded random source and the growing mesh.
class TownBuilder : public SeededDraws {
 public:
  explicit TownBuilder(unsigned seed) : SeededDraws(seed) {}

  void add(const TriangleMesh& m) { mesh_.append(m); }

  /// A tree standing on flat ground: trunk and a conifer's cone or a broadleaf crown.
  void addTree(const V2& p, double height) {
    add(makeCylinder(V3(p.x(), p.y(), -0.5), V3::UnitZ(), uniform(0.15, 0.4), height + 0.5, 8));
    if (chance(0.4)) {
      add(makeCone(V3(p.x(), p.y(), 0.35 * height), uniform(1.5, 2.8), 0.75 * height + 2.0, 10));
    } else {
      const double r = uniform(2.0, 4.0);
      add(makeEllipsoid(V3(p.x(), p.y(), height), V3(r, r * uniform(0.8, 1.0), uniform(1.5, 3.0)), 1));
    }
  }

  TriangleMesh take() { return std::move(mesh_); }

 private:
  TriangleMesh mesh_;
};

/// Posts of `side` m square under a roof at `z`, every `spacing` m along x from x0 to x1 at y.
void addPosts(std::vector<Box>& out, double x0, double x1, double y, double spacing, double z, double side) {
  for (double x = x0; x <= x1 + 1e-9; x += spacing) {
    out.push_back(box(x - side / 2, y - side / 2, 0, x + side / 2, y + side / 2, z));
  }
}

/// One block's buildings in local coordinates, by kind; trees of a park go to `trees`.
std::vector<Box> townBlock(int kind, TownBuilder& b, std::vector<V2>& trees) {
  std::vector<Box> out;
  switch (kind) {
    case 0: {  // courtyard block with a gateway 4 m high through the south wing
      const double h = b.uniform(12.0, 24.0), w = b.uniform(7.0, 10.0);
      out = {box(-18, 18 - w, 0, 18, 18, h), box(-18, -18 + w, 0, -18 + w, 18 - w, h),
             box(18 - w, -18 + w, 0, 18, 18 - w, h), box(-18, -18, 0, -2.5, -18 + w, h),
             box(2.5, -18, 0, 18, -18 + w, h), box(-2.5, -18, 4.5, 2.5, -18 + w, h)};
      break;
    }
    case 1: {  // towers over a plaza, the tallest two joined by a skybridge
      const double h1 = b.uniform(25.0, kCeiling), h2 = b.uniform(18.0, 36.0);
      out = {box(-18, -18, 0, -4, -4, h1), box(4, 4, 0, 18, 18, h2), box(-16, 6, 0, -6, 16, b.uniform(8.0, 16.0))};
      const double z = b.uniform(10.0, std::min(h1, h2) - 4.0);
      out.push_back(box(-6, -9, z, 6, -7, z + 3.0));
      out.push_back(box(4, -9, 0, 8, -4, z + 3.0));  // the bridge's landing on a low annex
      break;
    }
    case 2: {  // row houses along two sides, gardens behind
      const int n = b.uniformInt(4, 6);
      const double width = 36.0 / n;
      for (int i = 0; i < n; ++i) {
        const double x0 = -18 + i * width + 0.3, x1 = x0 + width - 0.6;
        out.push_back(box(x0, 8, 0, x1, 18, b.uniform(6.0, 12.0)));
        out.push_back(box(x0, -18, 0, x1, -8, b.uniform(6.0, 12.0)));
      }
      break;
    }
    case 3: {  // arcade: upper floors over a colonnade 4 m deep, 4.5 m high
      const double h = b.uniform(14.0, 28.0);
      out = {box(-18, -14, 0, 18, 18, h), box(-18, -18, 4.5, 18, -14, h)};
      addPosts(out, -17.0, 17.0, -17.5, 4.25, 4.5, 0.6);
      break;
    }
    case 4: {  // park: trees and a pavilion (a roof on four posts)
      const int n = b.uniformInt(8, 16);
      for (int i = 0; i < n; ++i) trees.emplace_back(b.uniform(-15, 15), b.uniform(-15, 15));
      out = {box(-4, -4, 3.5, 4, 4, 4.0)};
      for (double x : {-3.7, 3.7}) addPosts(out, x, x, -3.7, 1.0, 3.5, 0.3), addPosts(out, x, x, 3.7, 1.0, 3.5, 0.3);
      break;
    }
    case 5: {  // car park under a canopy 3 m high on rows of columns, a kiosk beside
      out = {box(-16, -12, 3.0, 16, 12, 3.4), box(10, 14, 0, 16, 18, 4.0)};
      for (double y : {-11.5, 0.0, 11.5}) addPosts(out, -15.5, 15.5, y, 7.75, 3.0, 0.4);
      break;
    }
    default: {  // warehouse with a loading roof over its south apron
      const double h = b.uniform(8.0, 14.0);
      out = {box(-16, -6, 0, 16, 16, h), box(-16, -14, 5.0, 16, -6, 5.4)};
      addPosts(out, -15.5, 15.5, -13.5, 6.2, 5.0, 0.3);
      break;
    }
  }
  return out;
}

/// The forest's southern edge at x: a wavy line across the box.
double forestEdge(double x, double phase) { return 130.0 + 14.0 * std::sin(x / 37.0 + phase) + 6.0 * std::sin(x / 11.0); }

}  // namespace

ProceduralScene townScene(unsigned seed) {
  TownBuilder b(seed);
  b.add(makeHeightfield(-kHalf - 2, -kHalf - 2, kHalf + 2, kHalf + 2, 32, 32, [](double, double) { return 0.0; }));
  const V2 home(-kHalf + 4.0, -kHalf + 4.0);
  const double phase = b.uniform(0.0, 2.0 * M_PI);
  // Blocks whose whole footprint lies south of the forest's edge; the first, at home, is a
  // plaza (left empty).
  std::vector<V2> trees;
  for (double cy = -kHalf + kPitch / 2; cy < kHalf; cy += kPitch) {
    for (double cx = -kHalf + kPitch / 2; cx < kHalf; cx += kPitch) {
      const V2 c(cx, cy);
      if (cy + kBlockHalf > std::min(forestEdge(cx - kBlockHalf, phase), forestEdge(cx + kBlockHalf, phase)) - 6.0) continue;
      if ((c - home).lpNorm<Eigen::Infinity>() < kBlockHalf + kHomeClear) continue;
      const int turns = b.uniformInt(0, 3);
      std::vector<V2> park;
      for (const Box& local : townBlock(b.uniformInt(0, 6), b, park)) b.add(makeBox(placeInBlock(local, c, turns)));
      for (const V2& t : park) trees.push_back(c + t);
    }
  }
  // The forest: from a few trees at its edge to a stand every 5-6 m deep inside.
  for (double y = forestEdge(-kHalf, phase) - 20.0; y < kHalf + 2.0; y += 4.0) {
    for (double x = -kHalf; x < kHalf; x += 4.0) {
      const double depth = y - forestEdge(x, phase);
      if (!b.chance(std::clamp(0.15 + depth / 80.0, 0.0, 0.55))) continue;
      trees.emplace_back(x + b.uniform(-1.5, 1.5), y + b.uniform(-1.5, 1.5));
    }
  }
  for (const V2& t : trees) {
    if ((t - home).norm() < kHomeClear + 4.0) continue;  // crowns reach 4 m out
    b.addTree(t, b.uniform(5.0, 14.0));
  }
  ProceduralScene s;
  s.mesh = b.take();
  s.box = box(-kHalf, -kHalf, 0.0, kHalf, kHalf, kHeight);
  s.home = V3(home.x(), home.y(), 0.0);
  return s;
}

}  // namespace sim_world
