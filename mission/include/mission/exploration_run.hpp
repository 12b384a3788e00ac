#pragma once
// One run of the closed loop: take-off and the initial scan, rounds (the strategy's decision,
// computed while the last route ends) and their flights, the stop rules, the way home.
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>

#include "config/mission_config.hpp"
#include "mission/exploration_strategy.hpp"
#include "mission/flight.hpp"
#include "mission/mission_result.hpp"
#include "sim_world/world.hpp"

namespace mission {

/// One round: the strategy's decision, with its compute time.
struct Round {
  StrategyPlan plan;
  double started_t = 0.0;  ///< mission time at which it began, s
  double ms = 0.0;         ///< its wall time
};

/// One run of the loop, and what its steps share: the result, the vehicle in flight, the
/// strategy and the round planned ahead.
class ExplorationRun {
 public:
  /// `start`: where the vehicle takes off (checkedStart).
  ExplorationRun(const config::MissionConfig& config, const std::string& planner,
                 const sim_world::World& world, const sim_world::Start& start, mapping::OccupancyMap& map,
                 mapping::FusedCloud& cloud, const MissionProgress& progress);
  ExplorationRun(const ExplorationRun&) = delete;  // plan_ahead_ and flight_ point into this one
  ExplorationRun& operator=(const ExplorationRun&) = delete;

  MissionResult run(const std::optional<MissionSnapshot>& resume, const CheckpointSink& checkpoint);

 private:
  static MissionResult named(const std::string& planner, const std::string& world,
                             std::uint64_t seed);

  void enter(MissionPhase phase) const;

  /// A new sortie: the climb from home to above it.
  void takeOff();

  void takeOffAndScan();

  /// The budget rule cuts routes short from now on (not on the way home), and the strategy may
  /// ask to plan again along them: at take-off and after every battery swap.
  void armTurnBack();

  /// When a battery is left: lands at home, swaps the battery, takes off again; false (and
  /// nothing done) when this sortie was the last.
  bool swapBattery();

  void resumeFrom(const MissionSnapshot& snapshot);

  /// Time to get home from p and land: the straight line times loop.home_path_factor, scaled
  /// by how much longer the last measured way home took than that (measureWayHome).
  double timeHome(const Eigen::Vector3d& p) const;

  /// Plans the path home from where the vehicle is (as the way home would) and keeps how much
  /// longer it takes to fly than timeHome's straight-line rule says: in a town the streets
  /// home are longer than 1.5 times the straight line, and the reserve would be spent on them.
  /// Map upkeep, not charged to a round.
  void measureWayHome();

  /// The budget rule, between rounds and along every route: only the way home is left of this
  /// sortie's battery.
  bool onlyTimeToGetHome(const Eigen::Vector3d& p, double t) const;

  /// Why exploration ends before the next round; empty while it goes on.
  std::string stopRule() const;

  void checkpointIfDue(const CheckpointSink& checkpoint);

  /// Where a route goes, for the log: what it flies to and where it ends.
  static std::string destination(const StrategyPlan& plan);

  /// The strategy's decision from `from`, with its compute time recorded.
  Round planRound(const VehicleState& from, const char* when);

  void discardAhead();

  /// The round planned while the last route was flown, from where it ends (its compute time
  /// overlapped the flight; the vehicle waits only for what is left of it), else a new one.
  Round nextRound();

  /// One round and the flight of its route; why exploration ends, or empty.
  std::string exploreRound();

  /// The way home and the landing; closes the sortie with why it ended.
  void returnAndLand(const std::string& ended_by);

  /// The result's totals once the vehicle is down for good.
  void finish();

  const config::MissionConfig& config_;
  const config::MissionParams& mp_;
  const Eigen::AlignedBox3d box_;
  mapping::OccupancyMap& map_;
  mapping::FusedCloud& cloud_;
  std::unique_ptr<ExplorationStrategy> strategy_;
  MissionResult result_;
  Flight flight_;  // fills result_
  const Eigen::Vector3d home_, above_home_;
  const double bubble_m_;  ///< the free bubble's radius at above_home_
  std::optional<Round> ahead_;
  Flight::RoundAhead plan_ahead_;
  int failures_ = 0;  ///< rounds in a row with nowhere to go
  double home_ratio_ = 1.0;  ///< the last measured way home over the straight-line rule's time, >= 1
  double next_checkpoint_t_ = 0.0;
};

}  // namespace mission
