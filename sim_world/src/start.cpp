#include "sim_world/start.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "describe.hpp"
#include "require_positive.hpp"

namespace sim_world {

namespace {

constexpr const char* kOwner = "sim_world start";
/// Spacing of the clearance checks up the climb column, m.
constexpr double kColumnStep = 0.1;
/// Slack on clearances, m: mesh vertices are floats to Embree.
constexpr double kSlack = 1e-3;
/// The default home is searched on a grid of this step over the box floor, m.
constexpr double kDefaultHomeStep = 0.5;

void validate(const StartParams& p) {
  requirePositive(p.vehicle_radius_m, kOwner, "vehicle_radius_m");
  requirePositive(p.climb_m, kOwner, "climb_m");
  requirePositive(p.search_step_m, kOwner, "search_step_m");
  if (!(p.safety_margin_m >= 0.0) || !(p.free_bubble_radius_m >= 0.0) || !(p.search_radius_m >= 0.0))
    throw std::invalid_argument(std::string(kOwner) + ": safety_margin_m, free_bubble_radius_m and "
                                "search_radius_m must be >= 0");
}

/// The first surface below `top` in its column (the box floor where there is none).
double groundBelow(const World& world, const Eigen::Vector3d& top) {
  const double floor = world.box().min().z();
  if (top.z() <= floor) return floor;
  const auto down = world.raycast(top, -Eigen::Vector3d::UnitZ(), top.z() - floor);
  return down ? std::max(floor, top.z() - *down) : floor;  // a float hit may fall a hair below the floor
}

/// Offsets in the horizontal plane of this step within `radius` (the origin first), nearest first.
std::vector<Eigen::Vector2d> ringOffsets(double radius, double step) {
  const int n = static_cast<int>(std::floor(radius / step));
  std::vector<Eigen::Vector2d> out;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const Eigen::Vector2d o = step * Eigen::Vector2d(i, j);
      if (o.norm() <= radius + 1e-9) out.push_back(o);
    }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.norm() < b.norm(); });
  return out;
}

}  // namespace

std::optional<std::string> whyNotFree(const World& world, const Eigen::Vector3d& home, const StartParams& p,
                                      Start* start) {
  validate(p);
  const Eigen::AlignedBox3d& box = world.box();
  const double r = p.vehicle_radius_m, rm = r + p.safety_margin_m;
  const Eigen::Vector3d lift_off = home + Eigen::Vector3d(0, 0, r + kGroundClearance);
  if (!box.contains(home) || !box.contains(lift_off)) return "it lies outside the box";
  if (world.insideSolid(lift_off)) return "the vehicle would rest inside a solid";
  if (world.clearance(lift_off, r) < r - kSlack) return "the resting vehicle touches a surface";
  // The climb: to climb_m, under the box top, and under a ceiling halfway to it.
  double top = lift_off.z() + p.climb_m;
  const double reach = box.max().z() - lift_off.z();
  if (const auto up = reach > 0 ? world.raycast(lift_off, Eigen::Vector3d::UnitZ(), reach) : std::nullopt) {
    const double ceiling = lift_off.z() + *up;
    if (ceiling - rm <= top) top = std::min(top, 0.5 * (home.z() + ceiling));
  }
  top = std::min(top, box.max().z() - rm);
  if (top < lift_off.z()) return "there is no room to climb: the box top or a ceiling is too low for the vehicle";
  const Eigen::Vector3d climb_top(lift_off.x(), lift_off.y(), top);
  // Up the column the vehicle keeps its radius and margin, less only towards its ground.
  for (double z = lift_off.z();; z = std::min(top, z + kColumnStep)) {
    const Eigen::Vector3d c(lift_off.x(), lift_off.y(), z);
    const double need = std::min(rm, z - home.z() - kGroundClearance);
    if (world.clearance(c, rm) < need - kSlack || world.insideSolid(c))
      return "the take-off column is not free at height " + describe(c);
    if (z >= top) break;
  }
  if (world.clearance(climb_top, rm) < rm - kSlack)
    return "the top of the climb " + describe(climb_top) + " is nearer a surface than the vehicle's radius and margin";
  if (start) {
    start->home = home;
    start->lift_off = lift_off;
    start->climb_top = climb_top;
    const auto bubble = [&](const Eigen::Vector3d& c) {
      return p.free_bubble_radius_m > 0 ? std::min(p.free_bubble_radius_m, world.clearance(c, p.free_bubble_radius_m))
                                        : 0.0;
    };
    start->lift_off_bubble_m = bubble(lift_off);
    start->climb_top_bubble_m = bubble(climb_top);
  }
  return std::nullopt;
}

Start freeStart(const World& world, const Eigen::Vector3d& home, const StartParams& p) {
  Start start;
  const std::optional<std::string> why = whyNotFree(world, home, p, &start);
  if (!why) return start;
  // Each position tried stands on the ground below the height the vehicle would rest at.
  const double from = home.z() + p.vehicle_radius_m + kGroundClearance;
  for (const Eigen::Vector2d& o : ringOffsets(p.search_radius_m, p.search_step_m)) {
    if (o.isZero()) continue;
    const Eigen::Vector3d above(home.x() + o.x(), home.y() + o.y(), from);
    const Eigen::Vector3d candidate(above.x(), above.y(), groundBelow(world, above));
    if (!whyNotFree(world, candidate, p, &start)) {
      start.moved_m = (candidate - home).norm();
      return start;
    }
  }
  std::ostringstream msg;
  msg.precision(3);
  msg << "the home " << describe(home) << " does not fit the vehicle (radius " << p.vehicle_radius_m << " m, margin "
      << p.safety_margin_m << " m): " << *why << "; no free start within " << p.search_radius_m << " m of it";
  throw std::invalid_argument(msg.str());
}

Eigen::Vector3d defaultHome(const World& world, const StartParams& p) {
  const Eigen::AlignedBox3d& box = world.box();
  const Eigen::Vector3d size = box.sizes();
  const Eigen::Vector2d corner(box.min().x() + std::min(4.0, size.x() / 4), box.min().y() + std::min(4.0, size.y() / 4));
  const double radius = (box.max().head<2>() - box.min().head<2>()).norm();
  for (const Eigen::Vector2d& o : ringOffsets(radius, kDefaultHomeStep)) {
    const Eigen::Vector2d xy = corner + o;
    if ((xy.array() < box.min().head<2>().array()).any() || (xy.array() > box.max().head<2>().array()).any()) continue;
    // Every surface of the column, and the box floor, is ground to try, the lowest first.
    const Eigen::Vector3d top(xy.x(), xy.y(), box.max().z());
    std::vector<double> grounds;
    for (const SurfaceCrossing& c : world.crossings(top, -Eigen::Vector3d::UnitZ(), size.z()))
      grounds.push_back(std::max(box.min().z(), top.z() - c.range));
    grounds.push_back(box.min().z());
    std::sort(grounds.begin(), grounds.end());
    for (double z : grounds) {
      const Eigen::Vector3d home(xy.x(), xy.y(), z);
      if (!whyNotFree(world, home, p)) return home;
    }
  }
  throw std::invalid_argument("sim_world: world '" + world.name() + "' has no free spot for a vehicle of radius " +
                              std::to_string(p.vehicle_radius_m) + " m to take off from (give world.home_m)");
}

}  // namespace sim_world
