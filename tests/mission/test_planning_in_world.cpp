// Planning against a simulated world's ground truth: the map is built from the simulated
// scanner's sweeps, paths are planned in it under the pessimistic policy, and every path is
// sampled densely against the world's exact geometry (not the map) for collisions.
#include <gtest/gtest.h>

#include <random>

#include "mapping/collision_model.hpp"
#include "mapping/occupancy_map.hpp"
#include "planning/path_planner.hpp"
#include "sim_world/sensor.hpp"
#include "sim_world/world.hpp"

namespace {

/// Hovers at each position while a rotating 2-D scanner turns, fusing every sweep.
mapping::OccupancyMap scanFrom(const sim_world::World& world,
                               const std::vector<Eigen::Vector3d>& stations) {
  mapping::OccupancyMap map(mapping::MapParams{});
  sim_world::Hokuyo2DParams hp;
  hp.motion = sim_world::Hokuyo2DParams::Motion::Rotating;
  hp.beams = 541;
  const sim_world::Hokuyo2D sensor(hp);
  std::mt19937 rng(5);
  for (const Eigen::Vector3d& p : stations) {
    const sim_world::Trajectory hover({{p, 0.0, 0.0}, {p, 0.0, 2.0}});
    mapping::Scan scan;
    for (const sim_world::SensorScan& s : sensor.scans(world, hover, 0.0, 2.0, rng)) {
      for (const sim_world::Return& r : s.returns) {
        (r.hit ? scan.hits : scan.misses).push_back(r.end);
        (r.hit ? scan.hit_origins : scan.miss_origins).push_back(r.origin);
      }
    }
    map.insertScan(scan);
  }
  return map;
}

TEST(PlanningInWorld, NoPlannedPathTouchesTheGroundTruth) {
  const sim_world::World world = sim_world::World::procedural("urban", 1);
  std::vector<Eigen::Vector3d> stations;
  for (double x = -24; x <= 24; x += 16)
    for (double y = -24; y <= 24; y += 16) stations.emplace_back(x, y, 29.0);
  const mapping::OccupancyMap map = scanFrom(world, stations);

  const mapping::VehicleShape shape;  // sphere r = 0.5 m + 0.3 m margin
  const mapping::CollisionModel model(map, shape, mapping::UnknownPolicy::Pessimistic);
  planning::PlanningParams params;
  params.box_min = world.box().min();
  params.box_max = world.box().max();
  params.time_budget_s = 0.2;
  const planning::PathPlanner planner(model, params);

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-30, 30), uz(2, 30);
  int planned = 0, queries = 0;
  while (queries < 30) {
    const Eigen::Vector3d a(ux(rng), ux(rng), uz(rng)), b(ux(rng), ux(rng), uz(rng));
    if (!planner.isValid(a) || !planner.isValid(b)) continue;
    ++queries;
    const std::optional<planning::Path> path = planner.plan(a, b);
    if (!path) continue;
    ++planned;
    for (std::size_t i = 0; i + 1 < path->size(); ++i) {
      const Eigen::Vector3d& p = (*path)[i];
      const Eigen::Vector3d d = (*path)[i + 1] - p;
      const int samples = static_cast<int>(std::ceil(d.norm() / 0.05)) + 1;
      for (int k = 0; k <= samples; ++k) {
        const Eigen::Vector3d q = p + d * (double(k) / samples);
        ASSERT_FALSE(world.collides(q, shape.boundingRadius()))
            << "query " << queries << " segment " << i << " at " << q.transpose();
      }
    }
  }
  EXPECT_GE(planned, 20) << "most queries between known free positions should find a path";
}

}  // namespace
