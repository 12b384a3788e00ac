// FUEL's parts on known maps (what a viewpoint sees, the viewpoints of a cluster, the cost of
// a leg, the tour and its refinement) and the strategy in the closed loop.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>

#include "mapping/collision_model.hpp"
#include "mission/exploration_mission.hpp"
#include "mission/fuel.hpp"
#include "planning/tour_order.hpp"
#include "sim_world/mesh.hpp"

namespace {

using Eigen::AlignedBox3d;
using Eigen::Vector3d;

constexpr double kRes = 0.25;
/// A room of x in [0, 5], y in [-3, 3], z in [0, 3], known free, walled by occupied cells on
/// every side but +x, where the unknown begins: its frontier is the layer of cells at x = 4.875.
const AlignedBox3d kRoom(Vector3d(0, -3, 0), Vector3d(5, 3, 3));
/// The slab of occupied cells that `occluded` adds across the room, low down.
const AlignedBox3d kSlab(Vector3d(3, -3, 0), Vector3d(3.25, 3, 1));

void fill(octomap::OcTree& t, const AlignedBox3d& box, bool occupied) {
  for (double x = box.min().x() + kRes / 2; x < box.max().x(); x += kRes)
    for (double y = box.min().y() + kRes / 2; y < box.max().y(); y += kRes)
      for (double z = box.min().z() + kRes / 2; z < box.max().z(); z += kRes) t.updateNode(x, y, z, occupied);
}

mapping::OccupancyMap room(bool occluded) {
  octomap::OcTree t(kRes);
  fill(t, kRoom, false);
  const Vector3d lo = kRoom.min(), hi = kRoom.max();
  for (const AlignedBox3d& wall : {AlignedBox3d(Vector3d(lo.x() - kRes, lo.y(), lo.z()), Vector3d(lo.x(), hi.y(), hi.z())),
                                   AlignedBox3d(Vector3d(lo.x() - kRes, lo.y() - kRes, lo.z() - kRes), Vector3d(hi.x(), lo.y(), hi.z() + kRes)),
                                   AlignedBox3d(Vector3d(lo.x() - kRes, hi.y(), lo.z() - kRes), Vector3d(hi.x(), hi.y() + kRes, hi.z() + kRes)),
                                   AlignedBox3d(Vector3d(lo.x() - kRes, lo.y(), lo.z() - kRes), Vector3d(hi.x(), hi.y(), lo.z())),
                                   AlignedBox3d(Vector3d(lo.x() - kRes, lo.y(), hi.z()), Vector3d(hi.x(), hi.y(), hi.z() + kRes))})
    fill(t, wall, true);
  if (occluded) fill(t, kSlab, true);
  const std::string path = ::testing::TempDir() + "fuel_room.ot";
  t.write(path);
  return mapping::OccupancyMap::load(path);
}

std::vector<Vector3d> frontierLayer() {
  std::vector<Vector3d> cells;
  for (double y = -3 + kRes / 2; y < 3; y += kRes)
    for (double z = kRes / 2; z < 3; z += kRes) cells.emplace_back(5 - kRes / 2, y, z);
  return cells;
}

/// Whether the segment a-b passes through the inside of `box` (slab test).
bool crosses(const Vector3d& a, const Vector3d& b, const AlignedBox3d& box) {
  double t0 = 0, t1 = 1;
  for (int k = 0; k < 3; ++k) {
    const double d = b[k] - a[k];
    if (std::abs(d) < 1e-12) {
      if (a[k] <= box.min()[k] || a[k] >= box.max()[k]) return false;
      continue;
    }
    double u = (box.min()[k] - a[k]) / d, v = (box.max()[k] - a[k]) / d;
    if (u > v) std::swap(u, v);
    t0 = std::max(t0, u), t1 = std::min(t1, v);
  }
  return t0 < t1;
}

/// The frontier cells a camera of hfov x vfov (deg) at p facing yaw sees, counted by angles.
int expectedInFrustum(const Vector3d& p, double yaw, double hfov, double vfov, double range, bool occluded) {
  int n = 0;
  for (const Vector3d& c : frontierLayer()) {
    const Vector3d d = c - p;
    const double along = d.x() * std::cos(yaw) + d.y() * std::sin(yaw), across = -d.x() * std::sin(yaw) + d.y() * std::cos(yaw);
    const bool inside = along > 0 && std::abs(std::atan2(across, along)) <= hfov / 2 * M_PI / 180 &&
                        std::abs(std::atan2(d.z(), along)) <= vfov / 2 * M_PI / 180 && d.norm() <= range;
    if (inside && !(occluded && crosses(c, p, kSlab))) ++n;
  }
  return n;
}

struct Room {
  explicit Room(bool occluded) : map(room(occluded)), tracker(map, kRoom.intersection(AlignedBox3d(Vector3d(-1, -4, -1), Vector3d(6, 4, 4)))) {
    tracker.update(map);
  }
  mapping::OccupancyMap map;
  mapping::FrontierTracker tracker;
};

}  // namespace

TEST(FuelView, TheTrackerSeesTheRoomsFrontierLayer) {
  Room r(false);
  for (const Vector3d& c : frontierLayer()) ASSERT_TRUE(r.tracker.isFrontier(c)) << c.transpose();
  EXPECT_FALSE(r.tracker.isFrontier(Vector3d(4.625, 0.125, 1.375)));
  EXPECT_EQ(r.tracker.occupancy(Vector3d(2, 0, 1)), mapping::Occupancy::Free);
  EXPECT_EQ(r.tracker.occupancy(Vector3d(-0.1, 0, 1)), mapping::Occupancy::Occupied);
  EXPECT_EQ(r.tracker.occupancy(Vector3d(5.1, 0, 1)), mapping::Occupancy::Unknown);
  EXPECT_EQ(r.tracker.frontierCells(r.map, kRoom).size(), frontierLayer().size());
  EXPECT_TRUE(r.tracker.clearLine(Vector3d(4.875, 0.125, 1.375), Vector3d(1, 0.1, 1.4)));
  EXPECT_FALSE(r.tracker.clearLine(Vector3d(4.875, 0.125, 1.375), Vector3d(5.6, 0.1, 1.4))) << "into the unknown";
}

TEST(FuelView, ACameraSeesTheFrontierCellsInItsFrustumAndInSight) {
  const Vector3d p(1.1, 0.13, 1.37);
  for (const bool occluded : {false, true}) {
    Room r(occluded);
    const mission::SensorView camera = mission::SensorView::frustum(80, 60, 10.0, {});
    const std::vector<Vector3d> cells = frontierLayer();
    for (const double yaw : {0.0, 0.3, -0.5}) {
      const int expected = expectedInFrustum(p, yaw, 80, 60, 10.0, occluded);
      EXPECT_EQ(mission::countVisibleCells(p, yaw, cells, camera, r.tracker), expected) << "yaw " << yaw;
      EXPECT_GT(expected, occluded ? 50 : 150);
    }
    EXPECT_EQ(mission::countVisibleCells(p, M_PI, cells, camera, r.tracker), 0) << "facing away";
    EXPECT_EQ(mission::countVisibleCells(p, 0.0, cells, mission::SensorView::frustum(80, 60, 3.0, {}), r.tracker), 0)
        << "every cell lies more than 3 m away";
  }
  Room r(true);
  // The paper's downward fan, swept round on arrival: everything up to 45 deg above the
  // horizontal, or up to the horizontal for a 180 deg fan.
  const mission::SensorView fan = mission::SensorView::band(-90, 45, 10.0, 180);
  EXPECT_EQ(mission::countVisibleCells(p, 2.0, frontierLayer(), fan, r.tracker), expectedInFrustum(p, 0, 179.9, 179.9, 10, true));
  int low = 0;
  for (const Vector3d& c : frontierLayer()) low += c.z() <= p.z() && !crosses(c, p, kSlab);
  EXPECT_EQ(mission::countVisibleCells(p, 2.0, frontierLayer(), mission::SensorView::band(-90, 0, 10.0, 180), r.tracker), low);
}

TEST(FuelView, TheMissionsSensorGivesTheView) {
  config::MissionConfig c;
  c.mission.sensor = config::SensorKind::Hokuyo2D;
  mission::SensorView v = mission::SensorView::of(c);
  EXPECT_EQ(v.sweepDeg(), 180.0);
  EXPECT_EQ(v.rangeM(), 30.0);
  EXPECT_TRUE(v.sees(Vector3d::Zero(), 0, Vector3d(5, 0, 4.9)));   // 44 deg up, any heading
  EXPECT_TRUE(v.sees(Vector3d::Zero(), 0, Vector3d(-5, 2, -20)));
  EXPECT_FALSE(v.sees(Vector3d::Zero(), 0, Vector3d(5, 0, 5.2)));  // above the fan's edge
  c.hokuyo.motion = sim_world::Hokuyo2DParams::Motion::Rotating;
  EXPECT_EQ(mission::SensorView::of(c).sweepDeg(), 0.0) << "a rotating fan sweeps by itself";
  c.mission.sensor = config::SensorKind::DepthCamera;
  c.camera.max_range = 4.5;
  c.map.max_range = 4.0;
  v = mission::SensorView::of(c);
  EXPECT_EQ(v.rangeM(), 4.0) << "no farther than the map fuses";
  EXPECT_EQ(v.sweepDeg(), 0.0);
  EXPECT_TRUE(v.sees(Vector3d::Zero(), M_PI / 2, Vector3d(0, 3, 0)));
  EXPECT_FALSE(v.sees(Vector3d::Zero(), 0, Vector3d(0, 3, 0)));
}

TEST(FuelViewpoints, RingSamplesInFreeSpaceFaceTheClusterAndAreRankedByWhatTheySee) {
  Room r(true);
  mapping::VehicleShape shape;
  shape.size = Vector3d::Constant(0.2);
  shape.safety_margin = 0.1;
  const mapping::CollisionModel collision(r.map, shape);
  planning::PlanningParams pp;
  pp.box_min = kRoom.min();
  pp.box_max = kRoom.max();
  const planning::PathPlanner planner(collision, pp);
  const mapping::TrackedFrontier cluster = mapping::makeFrontier(frontierLayer(), 0.3);
  const mission::SensorView camera = mission::SensorView::frustum(80, 60, 4.5, {});
  const config::FuelStrategyParams params;
  const auto views = mission::sampleViewpoints(cluster, params, camera, planner, r.tracker);
  ASSERT_GE(views.size(), 10u);
  for (std::size_t k = 0; k < views.size(); ++k) {
    const auto& v = views[k];
    EXPECT_TRUE(planner.isValid(v.position));
    EXPECT_LT(v.position.x(), 5.0 - 0.3) << "in the known room, clear of the unknown";
    EXPECT_NEAR(v.position.z(), cluster.centroid.z(), 1e-9);
    const double r_xy = (v.position - cluster.centroid).head<2>().norm();
    EXPECT_TRUE(r_xy > 1.5 - 1e-9 && r_xy < 2.5 + 1e-9) << r_xy;
    EXPECT_LT(std::abs(std::remainder(v.yaw - 0.0, 2 * M_PI)), M_PI / 2) << "facing the +x layer";
    EXPECT_EQ(v.visible, mission::countVisibleCells(v.position, v.yaw, cluster.filtered, camera, r.tracker));
    EXPECT_GT(v.visible, params.min_visible_cells);
    if (k > 0) {
      EXPECT_LE(v.visible, views[k - 1].visible);
    }
  }
  config::FuelStrategyParams strict = params;
  strict.min_visible_cells = 10000;
  EXPECT_TRUE(mission::sampleViewpoints(cluster, strict, camera, planner, r.tracker).empty());
}

TEST(FuelCost, BlockedLegsAreCostedByTheWayRoundThroughKnownFreeSpace) {
  Room open(false), blocked(true);
  const Vector3d a(2, 0.1, 0.5), b(4.5, 0.1, 0.5), unknown(5.6, 0.1, 1.5);
  mission::FreeSpaceLengths free_room(open.tracker, kRoom, 0.25, 0.3, kRes);
  const std::vector<double> direct = free_room.lengthsFrom(a, {b, unknown});
  EXPECT_GE(direct[0], 2.5 - 1e-9);
  EXPECT_LT(direct[0], 2.5 * 1.2) << "nearly the straight line (the grid's moves and the joins to it)";
  EXPECT_TRUE(std::isinf(direct[1])) << "no way into the unknown";
  mission::FreeSpaceLengths slab_room(blocked.tracker, kRoom, 0.25, 0.3, kRes);
  // Over the slab (1 m high) with 0.3 m to spare: the shortest way climbs to its corner
  // (2.7, 1.3), runs to (3.55, 1.3) and goes down, 3.15 m in all.
  const double over = slab_room.lengthsFrom(a, {b})[0];
  EXPECT_GT(over, 3.15 - 1e-9);
  EXPECT_LT(over, 3.15 * 1.2);
  EXPECT_TRUE(free_room.straight(a, b));
  EXPECT_FALSE(slab_room.straight(a, b)) << "through the slab";
  EXPECT_TRUE(slab_room.straight(a + Vector3d(0, 0, 1.0), b + Vector3d(0, 0, 1.0))) << "over it, 0.5 m clear";
  EXPECT_FALSE(slab_room.straight(a + Vector3d(0, 0, 0.7), b + Vector3d(0, 0, 0.7))) << "0.2 m over it, less than the clearance";
}

TEST(FuelCost, TheSlowerOfTravelAndTurnWithTheMotionTermOnTheTravel) {
  planning::FlightLimits lim;
  lim.vmax = 2.0;
  lim.yaw_rate = 0.9;
  const Vector3d a(0, 0, 1), b(4, 0, 1);
  EXPECT_NEAR(mission::fuelLegCost(4.0, a, 0, b, 0, Vector3d::Zero(), lim, 1.5), 2.0, 1e-12);
  EXPECT_NEAR(mission::fuelLegCost(4.0, a, 0, b, M_PI / 2, Vector3d::Zero(), lim, 1.5), 2.0, 1e-12) << "the turn fits";
  EXPECT_NEAR(mission::fuelLegCost(4.0, a, 0, b, M_PI, Vector3d::Zero(), lim, 1.5), M_PI / 0.9, 1e-12);
  EXPECT_NEAR(mission::fuelLegCost(0.2, a, 3.0, a, -3.0, Vector3d::Zero(), lim, 1.5), (2 * M_PI - 6.0) / 0.9, 1e-12)
      << "yaw turns the short way round";
  EXPECT_NEAR(mission::fuelLegCost(4.0, a, 0, b, 0, Vector3d(0, 2, 0), lim, 1.5), 2.0 + 1.5 * M_PI / 2, 1e-12);
  EXPECT_NEAR(mission::fuelLegCost(4.0, a, 0, b, 0, Vector3d(-1, 0, 0), lim, 1.5), 2.0 + 1.5 * M_PI, 1e-12);
  EXPECT_NEAR(mission::fuelLegCost(4.0, a, 0, b, 0, Vector3d(1, 0, 0), lim, 1.5), 2.0, 1e-12) << "straight on: no term";
  EXPECT_NEAR(mission::fuelLegCost(9.0, a, 0, b, 0, Vector3d::Zero(), lim, 1.5), 4.5, 1e-12) << "the path's length counts";
}

TEST(FuelTour, TheOpenTourHasTheKnownBestOrderAndTheMotionTermChangesIt) {
  planning::FlightLimits lim;
  lim.vmax = 2.0;
  lim.yaw_rate = 0.9;
  // The vehicle at the origin; a viewpoint behind it to the left, three ahead on a line; all
  // facing +x, so that only travel counts.
  const std::vector<Vector3d> points{Vector3d(0, 0, 1), Vector3d(-1, 2, 1), Vector3d(2, 0, 1), Vector3d(3, 0, 1),
                                     Vector3d(4, 0, 1)};
  const std::vector<double> yaws(points.size(), 0.0);
  const auto straight = [&](int i, int j) { return (points[std::size_t(j)] - points[std::size_t(i)]).norm(); };
  const auto order = [&](const Vector3d& motion) {
    const Eigen::MatrixXd cost = mission::fuelTourCosts(points, yaws, motion, straight, lim, 1.5);
    EXPECT_EQ(cost.col(0).norm(), 0.0) << "the tour is open";
    EXPECT_NEAR(cost(2, 3), 0.5, 1e-12);
    EXPECT_NEAR(cost(3, 2), 0.5, 1e-12);
    return planning::orderTour(cost, 12, 8, 1);
  };
  // At rest: behind first, then along the line, (sqrt 5 + sqrt 13) / 2 + 1 = 3.92 s, against
  // 4.69 s for the line first and the one behind last.
  EXPECT_EQ(order(Vector3d::Zero()), (std::vector<int>{1, 2, 3, 4}));
  // Moving along +x, turning back (117 deg) costs 1.5 s/rad more: the line first, then back.
  EXPECT_EQ(order(Vector3d(2, 0, 0)), (std::vector<int>{2, 3, 4, 1}));
}

TEST(FuelTour, RefinementPicksTheCheapestSequenceNotTheBestViewpoints) {
  // Two clusters; the first's best viewpoint lies off the way, its second on it.
  const std::vector<std::vector<mission::FuelViewpoint>> groups{
      {{Vector3d(2, 5, 1), 0.0, 40}, {Vector3d(2, 0.5, 1), 0.0, 35}},
      {{Vector3d(6, 0, 1), 0.0, 50}, {Vector3d(6, 3, 1), 0.0, 45}}};
  planning::FlightLimits lim;
  const mission::RefineLeg leg = [&](int, const mission::FuelViewpoint* from, const mission::FuelViewpoint& to) {
    const Vector3d a = from ? from->position : Vector3d(0, 0, 1);
    return mission::fuelLegCost((to.position - a).norm(), a, 0, to.position, to.yaw, Vector3d::Zero(), lim, 1.5);
  };
  EXPECT_EQ(mission::refineLocalTour(groups, leg), (std::vector<int>{1, 0})) << "the last group's best only";
  EXPECT_TRUE(mission::refineLocalTour({groups[0], {}}, leg).empty());
}

// ---- in the closed loop ---------------------------------------------------------------------

namespace {

/// A 10 x 8 x 3 m room with a wall half across it and a crate: home in a corner.
sim_world::World smallRoom() {
  const double t = 0.2;
  sim_world::TriangleMesh m = sim_world::makeHeightfield(-t, -t, 10 + t, 8 + t, 4, 4, [](double, double) { return 0.0; });
  for (const AlignedBox3d& b : {AlignedBox3d(Vector3d(-t, -t, 0), Vector3d(0, 8 + t, 3.5)),
                                AlignedBox3d(Vector3d(10, -t, 0), Vector3d(10 + t, 8 + t, 3.5)),
                                AlignedBox3d(Vector3d(0, -t, 0), Vector3d(10, 0, 3.5)),
                                AlignedBox3d(Vector3d(0, 8, 0), Vector3d(10, 8 + t, 3.5)),
                                AlignedBox3d(Vector3d(5, 0, 0), Vector3d(5.2, 5, 3.5)),
                                AlignedBox3d(Vector3d(7, 5.5, 0), Vector3d(8, 6.5, 1.0))})
    m.append(sim_world::makeBox(b));
  return sim_world::World::fromMesh("room", m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(10, 8, 3)), Vector3d(1.5, 1.5, 0));
}

config::MissionConfig fuelRoomConfig() {
  config::MissionConfig c = config::loadMissionConfig(std::string(NBV_BENCH_CONFIG_DIR) + "/explore_fuel.yaml");
  c.map.resolution = 0.2;  // lighter than the paper's 0.1 m, for a test
  c.camera.width = 96;
  c.camera.height = 72;
  c.camera.rate_hz = 10.0;
  c.mission.flight_time_budget_s = 400.0;
  c.coverage.samples_per_m2 = 2.0;
  c.coverage.tau = 0.15;
  return c;
}

}  // namespace

TEST(FuelInTheLoop, ExploresASmallRoomToNinetyPercentWithoutContactAndSaysWhyItEnds) {
  const config::MissionConfig c = fuelRoomConfig();
  mission::ExplorationMission run(c, smallRoom(), "fuel");
  const mission::MissionResult r = run.run();
  EXPECT_TRUE(r.collisions.empty());
  EXPECT_TRUE(r.landed_home) << r.termination;
  EXPECT_GE(r.coverage.last().surface, 0.9) << r.termination;
  EXPECT_NE(r.termination.find("no gain left"), std::string::npos) << r.termination;
  EXPECT_LT(r.exploration_time_s, c.mission.flight_time_budget_s - c.mission.reserve_s);
  EXPECT_GE(r.rounds_by_goal.at("viewpoint"), 5);
}

TEST(FuelInTheLoop, ASceneWhereNoViewpointSeesAFrontierEndsWithThatReason) {
  config::MissionConfig c = fuelRoomConfig();
  c.fuel.min_visible_cells = 100000;  // no sample can see that many cells
  const mission::MissionResult r = mission::ExplorationMission(c, smallRoom(), "fuel").run();
  EXPECT_NE(r.termination.find("no viewpoint sees more than 100000 cells"), std::string::npos) << r.termination;
  EXPECT_TRUE(r.landed_home);
  EXPECT_LE(r.rounds, c.loop.max_empty_rounds);
}
