#include "mission/exploration_run.hpp"

#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <octomap/OcTree.h>

#include "mission/return_home.hpp"
#include "planning/path_planner.hpp"
#include "mission/strategies.hpp"
#include "planning/trajectory.hpp"
#include "stopwatch.hpp"

namespace mission {

namespace {
/// The stop rule that a battery swap answers.
constexpr const char* kFlightTimeBudget = "flight-time budget";

/// The index of the first pose flown at or after mission time `since`.
std::size_t firstPoseSince(const std::vector<sim_world::Pose>& poses, double since) {
  const auto first = std::lower_bound(poses.begin(), poses.end(), since,
                                      [](const sim_world::Pose& p, double t) { return p.t < t; });
  return static_cast<std::size_t>(first - poses.begin());
}
}  // namespace

ExplorationRun::ExplorationRun(const config::MissionConfig& config, const std::string& planner,
                               const sim_world::World& world, const sim_world::Start& start,
                               mapping::OccupancyMap& map, mapping::FusedCloud& cloud,
                               const MissionProgress& progress)
    : config_(config),
      mp_(config.mission),
      box_(world.box()),
      map_(map),
      cloud_(cloud),
      strategy_(makeStrategy(planner, config, box_)),
      result_(named(planner, world.name(), config.mission.seed)),
      flight_(config, world, start, map, cloud, result_, progress, strategy_->readsFrontiers()),
      home_(start.lift_off),
      above_home_(start.climb_top),
      bubble_m_(start.climb_top_bubble_m) {
  plan_ahead_.start = [this](const VehicleState& route_end) {
    ahead_ = planRound(route_end, " (planned ahead)");
    ++result_.rounds_planned_ahead;
    return ahead_->plan.empty() ? std::numeric_limits<double>::infinity() : ahead_->started_t + ahead_->ms / 1000.0;
  };
}

MissionResult ExplorationRun::run(const std::optional<MissionSnapshot>& resume,
                                  const CheckpointSink& checkpoint) {
  if (resume) {
    resumeFrom(*resume);
  } else {
    takeOffAndScan();
  }
  armTurnBack();
  next_checkpoint_t_ = flight_.t() + config_.loop.checkpoint_interval_s;
  while (result_.termination.empty()) {
    measureWayHome();
    result_.termination = stopRule();
    if (result_.termination == kFlightTimeBudget && swapBattery()) {
      result_.termination.clear();
      continue;
    }
    if (!result_.termination.empty()) break;
    checkpointIfDue(checkpoint);
    result_.termination = exploreRound();
  }
  result_.exploration_time_s = flight_.t();
  spdlog::info("[{:7.1f} s] exploration ends: {}", flight_.t(), result_.termination);
  returnAndLand(result_.termination);
  finish();
  return std::move(result_);
}

MissionResult ExplorationRun::named(const std::string& planner, const std::string& world,
                                    std::uint64_t seed) {
  MissionResult r;
  r.planner = planner;
  r.world = world;
  r.seed = seed;
  return r;
}

void ExplorationRun::enter(MissionPhase phase) const {
  spdlog::info("[{:7.1f} s] {} (surface coverage {:.1f}%)", flight_.t(), toString(phase),
               100.0 * result_.coverage.last().surface);
}

void ExplorationRun::takeOff() {
  Sortie sortie;
  sortie.takeoff_t = flight_.t();
  result_.sorties.push_back(sortie);
  // The take-off column is clear (sim_world::freeStart checked it against the ground truth,
  // as the operator would look), though the downward scanner sees it only from above: the
  // climb is not re-validated.
  enter(MissionPhase::TakeOff);
  flight_.fly(straightRoute(flight_.pose(), above_home_, config_.planning.limits), "take-off",
              /*revalidate=*/false);
  // The downward scanner never sees the space the vehicle climbed into: it stays free.
  flight_.collision().setFreeBubble(above_home_, bubble_m_);
}

void ExplorationRun::takeOffAndScan() {
  const planning::FlightLimits& lim = config_.planning.limits;
  takeOff();
  enter(MissionPhase::InitialScan);
  planning::Route turn = planning::startRoute(flight_.pose().position, flight_.pose().yaw);
  planning::appendTurnInPlace(turn, 2.0 * M_PI, lim);
  flight_.fly(turn, "initial scan");
}

void ExplorationRun::resumeFrom(const MissionSnapshot& snapshot) {
  result_ = snapshot.result;
  flight_.resume(snapshot);
  flight_.collision().setFreeBubble(above_home_, bubble_m_);
  failures_ = snapshot.empty_rounds;
  spdlog::info("[{:7.1f} s] resumed after round {} (surface coverage {:.1f}%)", flight_.t(),
               result_.rounds, 100.0 * result_.coverage.last().surface);
}

double ExplorationRun::timeHome(const Eigen::Vector3d& p) const {
  const planning::FlightLimits& lim = config_.planning.limits;
  return home_ratio_ * planning::segmentFlightTime((p - above_home_).norm() * config_.loop.home_path_factor, lim) +
         planning::segmentFlightTime(mp_.takeoff_altitude_m, lim);
}

void ExplorationRun::measureWayHome() {
  const Eigen::Vector3d p = flight_.pose().position;
  const planning::FlightLimits& lim = config_.planning.limits;
  const double rule = planning::segmentFlightTime((p - above_home_).norm() * config_.loop.home_path_factor, lim);
  if (config_.loop.way_home_check_m <= 0.0 || (p - above_home_).norm() < config_.loop.way_home_check_m) return;
  Stopwatch watch;
  const planning::PathPlanner planner(flight_.collision(), config_.planning);
  if (planner.isValid(p) && planner.isValid(above_home_)) {
    if (const std::optional<planning::Path> path = planner.plan(p, above_home_)) {
      const double ratio = std::max(1.0, planning::legFlightTime(*path, flight_.pose().yaw, flight_.pose().yaw, lim) / rule);
      if (ratio > 1.2 * home_ratio_ || ratio < home_ratio_ / 1.2)
        spdlog::info("[{:7.1f} s] the way home takes {:.2f} times the straight-line rule's {:.0f} s", flight_.t(), ratio,
                     rule);
      home_ratio_ = ratio;
    }
  }
  result_.upkeep_ms["way home"] += watch.lap();
}

bool ExplorationRun::onlyTimeToGetHome(const Eigen::Vector3d& p, double t) const {
  const double in_air = t - result_.sorties.back().takeoff_t;
  return mp_.flight_time_budget_s - mp_.reserve_s - in_air <= timeHome(p);
}

void ExplorationRun::armTurnBack() {
  flight_.setTurnBack([this](const Eigen::Vector3d& p, double t) { return onlyTimeToGetHome(p, t); });
  flight_.setReplanDue([this](const VehicleState& now, double flown_s) {
    MapState state{map_, flight_.collision(), cloud_, box_, flight_.frontiers()};
    return strategy_->replanDue(state, now, flown_s);
  });
}

bool ExplorationRun::swapBattery() {
  const int flown = static_cast<int>(result_.sorties.size());
  if (flown >= mp_.batteries) return false;
  spdlog::info("[{:7.1f} s] battery {} of {} spent: landing at home to swap it", flight_.t(), flown,
               mp_.batteries);
  discardAhead();  // planned from a route's end the vehicle leaves for home
  returnAndLand(kFlightTimeBudget);
  if (!result_.landed_home) return false;
  enter(MissionPhase::BatterySwap);
  flight_.waitOnGround(mp_.battery_swap_s, "battery swap");
  takeOff();
  armTurnBack();
  return true;
}

std::string ExplorationRun::stopRule() const {
  if (result_.coverage.last().surface >= mp_.coverage_target) return "coverage target reached";
  if (onlyTimeToGetHome(flight_.pose().position, flight_.t())) return kFlightTimeBudget;
  if (result_.rounds >= mp_.max_rounds && !ahead_) return "round limit";
  return {};
}

void ExplorationRun::checkpointIfDue(const CheckpointSink& checkpoint) {
  if (!checkpoint || config_.loop.checkpoint_interval_s <= 0 || flight_.t() < next_checkpoint_t_)
    return;
  next_checkpoint_t_ = flight_.t() + config_.loop.checkpoint_interval_s;
  MissionSnapshot snapshot{result_, flight_.coverage().coveredSamples(), failures_};
  snapshot.result.flight_time_s = flight_.flightTime();
  if (ahead_) ++snapshot.result.rounds_discarded;  // a resumed run plans that round again
  checkpoint(snapshot);
}

std::string ExplorationRun::destination(const StrategyPlan& plan) {
  if (plan.empty()) return "";
  const Eigen::Vector3d& end = plan.route.waypoints.back().position;
  return fmt::format("; to {} at ({:.1f}, {:.1f}, {:.1f})", plan.goal, end.x(), end.y(), end.z());
}

Round ExplorationRun::planRound(const VehicleState& from, const char* when) {
  MapState state{map_, flight_.collision(), cloud_, box_, flight_.frontiers()};
  Round round{{}, flight_.t(), 0.0};
  Stopwatch watch;
  try {
    round.plan = strategy_->plan(state, from);
  } catch (const std::invalid_argument& e) {  // e.g. the vehicle's position is no longer free
    round.plan.note = std::string("round failed: ") + e.what();
  }
  round.ms = watch.lap();
  if (!round.plan.empty()) {
    const double sweep = strategy_->viewSweepDeg() * M_PI / 180.0;
    if (strategy_->sweepsOnArrival()) {
      planning::appendSweepOnArrival(round.plan.route, sweep, config_.planning.limits);
    } else {
      planning::appendTurnInPlace(round.plan.route, sweep, config_.planning.limits);
    }
  }
  ++result_.rounds;
  result_.round_ms.push_back(round.ms);
  result_.round_t.push_back(round.started_t);
  result_.round_map_nodes.push_back(map_.tree().size());
  ++result_.rounds_by_goal[round.plan.empty() ? "none" : round.plan.goal];
  for (const auto& [stage, stage_ms] : round.plan.compute_ms) result_.compute_ms[stage] += stage_ms;
  spdlog::info("[{:7.1f} s] round {}{}: {}{} ({:.0f} ms)", flight_.t(), result_.rounds, when,
               round.plan.note, destination(round.plan), round.ms);
  return round;
}

void ExplorationRun::discardAhead() {
  flight_.settle();  // it flew on only to join the route planned ahead
  if (!ahead_) return;
  strategy_->forgetLatestPlan();  // no round is planned between it and its discard
  ++result_.rounds_discarded;
  ahead_.reset();
}

Round ExplorationRun::nextRound() {
  if (!ahead_) {
    flight_.settle();
    return planRound({flight_.pose().position, flight_.pose().yaw, flight_.t()}, "");
  }
  Round round = std::move(*ahead_);
  ahead_.reset();
  return round;
}

std::string ExplorationRun::exploreRound() {
  enter(MissionPhase::Plan);
  const Eigen::Vector3d before_escape = flight_.pose().position;
  if (!flight_.escapeToFreeSpace(config_.loop.escape_radius_m))
    return "stuck: no free space within reach";
  if (flight_.pose().position != before_escape)
    discardAhead();  // it starts where the vehicle no longer is
  const Round round = nextRound();
  flight_.hover(round.started_t + round.ms / 1000.0 - flight_.t(), "waiting for rounds");
  const StrategyPlan& plan = round.plan;
  if (!plan.viewpoints.empty()) result_.last_viewpoints = plan.viewpoints;
  if (plan.empty()) {
    return ++failures_ >= config_.loop.max_empty_rounds ? "no gain left: " + plan.note
                                                        : std::string();
  }
  failures_ = 0;
  result_.last_route = plan.route;
  enter(MissionPhase::Fly);
  plan_ahead_.lead_s = config_.loop.plan_ahead_factor * round.ms / 1000.0;
  const bool may_plan_ahead =
      config_.loop.plan_ahead_factor > 0.0 && result_.rounds < mp_.max_rounds;
  if (!flight_.fly(plan.route, "flying", /*revalidate=*/true,
                   may_plan_ahead ? &plan_ahead_ : nullptr)) {
    discardAhead();  // the route did not end where the round was planned from
    if (!onlyTimeToGetHome(flight_.pose().position, flight_.t()))
      ++result_.replans;  // blocked, not cut short by the budget
  }
  return {};
}

void ExplorationRun::returnAndLand(const std::string& ended_by) {
  flight_.settle();
  enter(MissionPhase::ReturnHome);
  flight_.setTurnBack({});  // the way home is what the reserve is kept for
  flight_.setReplanDue({});
  flight_.escapeToFreeSpace(config_.loop.escape_radius_m);
  Sortie& sortie = result_.sorties.back();
  // Retraced, if it comes to that, over this sortie's poses only: they end at home.
  returnHome(flight_, config_, above_home_, result_.trajectory,
             firstPoseSince(result_.trajectory, sortie.takeoff_t));
  enter(MissionPhase::Land);
  // The last metre meets the ground within the safety margin: landing is not re-validated
  // (the vehicle descends the column it took off from).
  flight_.fly(straightRoute(flight_.pose(), home_, config_.planning.limits), "landing",
              /*revalidate=*/false);
  result_.landed_home = (flight_.pose().position - home_).norm() < 0.5;
  sortie.landing_t = flight_.t();
  sortie.surface_at_landing = result_.coverage.last().surface;
  sortie.ended_by = ended_by;
}

void ExplorationRun::finish() {
  result_.flight_time_s = flight_.flightTime();
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  result_.memory = {map_.tree().memoryUsage(), map_.tree().getNumLeafNodes(), cloud_.size(),
                    static_cast<std::size_t>(usage.ru_maxrss) * 1024};
  result_.backend = strategy_->backend();
  enter(MissionPhase::Done);
}

}  // namespace mission
