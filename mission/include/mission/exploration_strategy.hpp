#pragma once
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mapping/collision_model.hpp"
#include "mapping/frontiers.hpp"
#include "mapping/fused_cloud.hpp"
#include "mapping/occupancy_map.hpp"
#include "nbv/viewpoint.hpp"
#include "planning/route.hpp"

namespace mission {

/// What the vehicle knows when it decides where to go next.
struct MapState {
  const mapping::OccupancyMap& map;
  const mapping::CollisionModel& collision;
  mapping::FusedCloud& cloud;  ///< strategies take the new collider points from it
  Eigen::AlignedBox3d box;
  /// The map's frontiers over the box, brought up to date as scans are fused (as the collision
  /// model is), so that a round pays only for the changes since the last fusion.
  mapping::FrontierTracker& frontiers;
};

/// Where the vehicle is, and how it moves.
struct VehicleState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;  ///< rad
  double t = 0.0;    ///< mission time, s
  /// m/s; zero at rest. A round planned ahead gets the heading of motion at the route's end,
  /// where the vehicle flies on into the next route if it is ready in time (fly-through).
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

/// One round's decision: the route to fly next, or none and why.
struct StrategyPlan {
  planning::Route route;                   ///< the vehicle's position first; <2 waypoints = none
  double best_gain = 0.0;                  ///< the strategy's own gain unit
  std::vector<nbv::Viewpoint> viewpoints;  ///< NBVs or goals behind the route (for the report)
  std::map<std::string, double> compute_ms;  ///< wall time by stage
  std::string note;                        ///< why there is no route, or what was chosen
  /// What the route flies to ("nbvs", "frontier", "branch"); the summary counts rounds by it.
  std::string goal;

  bool empty() const { return route.waypoints.size() < 2; }
};

/// An exploration strategy (particle NBVs or a baseline) behind one small interface, so all
/// run in the same loop with the same sensor, vehicle and map.
class ExplorationStrategy {
 public:
  virtual ~ExplorationStrategy() = default;
  virtual std::string name() const = 0;
  /// Where its computation runs ("cpu", "cuda (NVIDIA H100 ...)").
  virtual std::string backend() const { return "cpu"; }
  virtual StrategyPlan plan(MapState& state, const VehicleState& vehicle) = 0;
  /// Whether plan() reads MapState::frontiers: only then does the flight keep them up to date
  /// as scans are fused.
  virtual bool readsFrontiers() const { return false; }
  /// The turn in place that ends each of its routes, deg (the loop appends it; 0 = none).
  virtual double viewSweepDeg() const { return 0.0; }
  /// Whether that turn is swept while the route's last segment arrives, as far as it has time
  /// to spare, rather than all in place.
  virtual bool sweepsOnArrival() const { return false; }
  /// Asked while a route of its is flown, after map updates, with the vehicle's state and the
  /// seconds flown on the route: true ends the route at its next waypoint (flying through, the
  /// first one ahead that the vehicle can still brake for) and plans the next round from
  /// there, as FUEL replans when the frontier
  /// changes and at a fixed interval. Not asked once the next round is being planned ahead.
  virtual bool replanDue(MapState& /*state*/, const VehicleState& /*now*/, double /*flown_s*/) { return false; }
  /// The loop will not fly the latest plan (the route it was planned to follow was cut short):
  /// what the strategy remembered of it as flown is forgotten.
  virtual void forgetLatestPlan() {}
};

}  // namespace mission
