#pragma once
// The simulated vehicle of the closed loop: it flies timed routes in the world while its
// sensor scans, fuses the sweeps into what it knows, and records what happened.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "config/mission_config.hpp"
#include "mapping/collision_model.hpp"
#include "mapping/frontiers.hpp"
#include "mapping/fused_cloud.hpp"
#include "mapping/occupancy_map.hpp"
#include "mission/exploration_strategy.hpp"
#include "mission/mission_result.hpp"
#include "planning/flight_limits.hpp"
#include "planning/route.hpp"
#include "sim_world/coverage.hpp"
#include "sim_world/sensor.hpp"
#include "sim_world/start.hpp"
#include "sim_world/vehicle.hpp"
#include "sim_world/world.hpp"

namespace mission {

/// The simulated vehicle in the world: flies timed routes while its sensor scans, and fuses
/// every sweep into the map, the cloud, the coverage meter and, for a strategy that reads
/// them, the frontiers. Holds the mission clock.
class Flight {
 public:
  /// The vehicle rests at `start`'s lift-off position, its free bubble around it.
  Flight(const config::MissionConfig& config, const sim_world::World& world, const sim_world::Start& start,
         mapping::OccupancyMap& map, mapping::FusedCloud& cloud, MissionResult& result,
         const MissionProgress& progress, bool keep_frontiers);

  /// Puts the vehicle where a snapshot left it, hovering, with the coverage it had seen.
  void resume(const MissionSnapshot& snapshot);

  double t() const { return pose_.t; }
  /// Mission time in the air so far: t() less the time on the ground between sorties.
  double flightTime() const { return pose_.t - ground_s_; }
  const sim_world::Pose& pose() const { return pose_; }
  mapping::CollisionModel& collision() { return collision_; }
  mapping::FrontierTracker& frontiers() { return frontiers_; }
  const sim_world::Coverage& coverage() const { return coverage_; }

  /// Called at every re-validation with the vehicle's position and the mission time: true
  /// stops the route there (the time left is what it takes to get home).
  using TurnBack = std::function<bool(const Eigen::Vector3d& position, double t)>;
  void setTurnBack(TurnBack turn_back) { turn_back_ = std::move(turn_back); }

  /// Called along a re-validated route, every scan batch, with the vehicle's (estimated)
  /// state and the seconds flown on it, until the next round is planned ahead: true ends the
  /// route at its next waypoint (ExplorationStrategy::replanDue).
  using ReplanDue = std::function<bool(const VehicleState& now, double flown_s)>;
  void setReplanDue(ReplanDue replan_due) { replan_due_ = std::move(replan_due); }

  /// The next round, computed while a route is flown: `start` is called once, when what is
  /// left of the route takes no longer than `lead_s` (with fly-through, `lead_s` more than the
  /// vehicle needs to stop from its speed then), with the map as it then stands and the
  /// vehicle's state where the route ends (its velocity the heading of motion there, with
  /// fly-through). It returns the mission time at which the round's route is ready to fly,
  /// +infinity when it has none.
  struct RoundAhead {
    double lead_s = 0.0;
    std::function<double(const VehicleState& route_end)> start;
  };

  /// Flies `route` (its first waypoint is where the vehicle is) while scanning, to its end or
  /// to the waypoint where the strategy asked to plan again (setReplanDue). Returns false when
  /// re-validation found the rest of the route blocked, or the turn-back rule fired, and the
  /// vehicle stopped.
  ///
  /// Fly-through (planning::FlightLimits::fly_through): where the round planned ahead has its
  /// route ready before the vehicle reaches the end, fly() returns then, the vehicle still in
  /// motion (moving()); the next fly() of a route that starts at that end flies on into it,
  /// the old end a corner of the joined route, re-timed from the vehicle's position and speed
  /// (planning::continueRoute). Anything else the vehicle is asked first flies it to the end,
  /// where it stops, as it would have. A replan asked mid-route ends the route at the first
  /// waypoint ahead that the vehicle can still stop at, past the junction of a joined route
  /// (the route beyond it was planned a moment ago; none past it: the route is flown on).
  bool fly(const planning::Route& route, const char* phase, bool revalidate = true,
           const RoundAhead* ahead = nullptr);

  /// Whether the vehicle left the last route in motion, to fly on into the next.
  bool moving() const { return carried_.has_value(); }
  /// Flies the route the vehicle left in motion to its end, where it stops (nothing when at
  /// rest): before a round is planned from where the vehicle is, or it turns for home.
  void settle();

  /// When new scans put the vehicle's own position in collision (an obstacle seen late, within
  /// the safety margin), moves it to the nearest position that is free, along a segment on
  /// which its body (without the margin) touches nothing occupied or unknown. The scans on the
  /// way can close the new position too (cells at a surface flip as beams graze them), so it
  /// moves again from there, a few times. Returns false when it is still not free.
  bool escapeToFreeSpace(double radius);

  /// One move of escapeToFreeSpace; false when no free position lies within `radius`. It goes
  /// to the nearest position that is free with one map cell to spare where there is one: a
  /// position just free is closed again by the next hits on the surface beside it (a cell a
  /// beam returned from stays occupied, MapParams::pin_after_hit_scans).
  bool moveToNearestFree(double radius);

  /// Hovers for `seconds`, scanning (the vehicle waits for a round's compute).
  void hover(double seconds, const char* phase);

  /// Stands on the ground for `seconds`, its sensor off (a battery swap): the mission clock
  /// runs on, the flight time does not.
  void waitOnGround(double seconds, const char* phase);

 private:
  /// One sweep of the sensor at `ts` along `traj`: its returns wait for the next fusion.
  void sense(const sim_world::Trajectory& traj, double ts);

  /// Inserts the sweeps gathered since the last call into the map and the cloud, and brings
  /// the collision model and (where kept) the frontiers up to date: map upkeep, not charged
  /// to a round.
  void fuse();

  /// Moves the vehicle on, adding to the path and the trajectory; a contact with the ground
  /// truth is recorded (once per touch) with the phase and what the map said.
  void moveTo(const sim_world::Pose& next);

  /// A coverage sample every loop.coverage_interval_s (volumetric every volume_interval_s).
  void sampleCoverage(bool force);

  /// The vehicle's flight of a route from where it is (the route's start speed its speed).
  sim_world::Trajectory trajectoryOf(const planning::Route& route);

  /// `route` joined to the route the vehicle left in motion (or that one flown to its end
  /// first, where they do not join); `route` itself when the vehicle is at rest.
  planning::Route flyingOnInto(const planning::Route& route);

  /// A route the vehicle is still flying on: `t` s into it, towards its waypoint `last`.
  struct Carried {
    planning::Route route;
    double t = 0.0;
    std::size_t last = 0;
  };

  const config::MissionConfig& config_;
  const sim_world::World& world_;
  mapping::OccupancyMap& map_;
  mapping::FusedCloud& cloud_;
  MissionResult& result_;
  const MissionProgress& progress_;
  std::unique_ptr<sim_world::Sensor> sensor_;
  sim_world::Vehicle vehicle_;
  sim_world::Coverage coverage_;
  mapping::CollisionModel collision_;
  mapping::FrontierTracker frontiers_;
  bool keep_frontiers_;  ///< the strategy reads the frontiers: they follow every fusion
  std::mt19937 rng_;
  sim_world::Pose pose_;
  mapping::Scan batch_;
  double batch_start_ = 0.0;
  double last_coverage_t_ = 0.0, last_volume_t_ = 0.0, volume_ = 0.0;
  double ground_s_ = 0.0;  ///< mission time spent on the ground between sorties
  bool touching_ = false;
  std::string phase_ = "take-off";
  TurnBack turn_back_;
  ReplanDue replan_due_;
  std::optional<Carried> carried_;
};

/// A route of one straight leg (take-off, landing).
planning::Route straightRoute(const sim_world::Pose& from, const Eigen::Vector3d& to,
                              const planning::FlightLimits& lim);

}  // namespace mission
