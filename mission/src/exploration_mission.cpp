#include "mission/exploration_mission.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <random>

#include "mapping/collision_model.hpp"
#include "mission/strategies.hpp"
#include "mission/world_loading.hpp"
#include "planning/path_planner.hpp"
#include "planning/route_planner.hpp"
#include "planning/route_validator.hpp"
#include "planning/trajectory.hpp"
#include "sim_world/coverage.hpp"
#include "sim_world/sensor.hpp"
#include "sim_world/vehicle.hpp"
#include "stopwatch.hpp"

namespace mission {

const char* toString(MissionPhase phase) {
  switch (phase) {
    case MissionPhase::TakeOff: return "take-off";
    case MissionPhase::InitialScan: return "initial scan";
    case MissionPhase::Plan: return "plan";
    case MissionPhase::Fly: return "fly";
    case MissionPhase::ReturnHome: return "return home";
    case MissionPhase::Land: return "land";
    case MissionPhase::Done: return "done";
  }
  return "?";
}

namespace {

std::unique_ptr<sim_world::Sensor> makeSensor(const MissionConfig& c) {
  switch (c.mission.sensor) {
    case SensorKind::Hokuyo2D: return std::make_unique<sim_world::Hokuyo2D>(c.hokuyo);
    case SensorKind::Lidar3D: return std::make_unique<sim_world::SpinningLidar>(c.lidar);
    case SensorKind::DepthCamera: return std::make_unique<sim_world::DepthCamera>(c.camera);
  }
  throw std::invalid_argument("unknown sensor kind");
}

sim_world::VehicleParams vehicleParams(const MissionConfig& c) {
  sim_world::VehicleParams v = c.localisation;
  v.vmax = c.planning.limits.vmax;
  v.amax = c.planning.limits.amax;
  v.yaw_rate = c.planning.limits.yaw_rate;
  return v;
}

/// The simulated vehicle in the world: flies timed routes while its sensor scans, and fuses
/// every sweep into the map, the cloud, the coverage meter and, for a strategy that reads
/// them, the frontiers. Holds the mission clock.
class Flight {
 public:
  Flight(const MissionConfig& config, const sim_world::World& world, const sim_world::Start& start, mapping::OccupancyMap& map,
         mapping::FusedCloud& cloud, MissionResult& result, const MissionProgress& progress,
         bool keep_frontiers)
      : config_(config),
        world_(world),
        map_(map),
        cloud_(cloud),
        result_(result),
        progress_(progress),
        sensor_(makeSensor(config)),
        vehicle_(vehicleParams(config)),
        coverage_(world, config.coverage),
        collision_(map, config.vehicle, mapping::UnknownPolicy::Pessimistic),
        frontiers_(map, world.box(), config.frontier.frontiers),
        keep_frontiers_(keep_frontiers),
        rng_(config.mission.seed) {
    // The vehicle stands on the ground: its centre is its own radius above home.
    pose_.position = start.lift_off;
    collision_.setFreeBubble(pose_.position, start.lift_off_bubble_m);
    result_.trajectory.push_back(pose_);
    sampleCoverage(true);
  }

  /// Puts the vehicle where a snapshot left it, hovering, with the coverage it had seen.
  void resume(const MissionSnapshot& snapshot) {
    pose_ = snapshot.result.trajectory.back();
    coverage_.markCovered(snapshot.covered);
    collision_.sync();
    if (keep_frontiers_) frontiers_.update(map_);
    rng_.seed(static_cast<std::mt19937::result_type>(config_.mission.seed * 7919u + snapshot.result.rounds));
    batch_start_ = last_coverage_t_ = last_volume_t_ = pose_.t;
    volume_ = snapshot.result.coverage.last().volume;
    touching_ = false;
  }

  double t() const { return pose_.t; }
  const sim_world::Pose& pose() const { return pose_; }
  mapping::CollisionModel& collision() { return collision_; }
  mapping::FrontierTracker& frontiers() { return frontiers_; }
  const sim_world::Coverage& coverage() const { return coverage_; }

  /// Called at every re-validation with the vehicle's position and the mission time: true
  /// stops the route there (the time left is what it takes to get home).
  using TurnBack = std::function<bool(const Eigen::Vector3d& position, double t)>;
  void setTurnBack(TurnBack turn_back) { turn_back_ = std::move(turn_back); }

  /// The next round, computed while a route is flown: `start` is called once, when what is
  /// left of the route takes no longer than `lead_s`, with the map as it then stands and the
  /// vehicle's state where the route ends.
  struct RoundAhead {
    double lead_s = 0.0;
    std::function<void(const VehicleState& route_end)> start;
  };

  /// Flies `route` (its first waypoint is where the vehicle is) while scanning. Returns false
  /// when re-validation found the rest of the route blocked, or the turn-back rule fired,
  /// and the vehicle stopped.
  bool fly(const planning::Route& route, const char* phase, bool revalidate = true,
           const RoundAhead* ahead = nullptr) {
    std::vector<sim_world::TimedWaypoint> legs;
    for (std::size_t i = 1; i < route.waypoints.size(); ++i) {
      const planning::Waypoint& w = route.waypoints[i];
      legs.push_back({w.position, w.yaw, w.t, w.sweep});
    }
    if (legs.empty()) return true;
    phase_ = phase;
    const double t0 = pose_.t;
    const sim_world::Trajectory traj = vehicle_.fly(pose_, legs, rng_());
    const planning::RouteValidator validator(collision_, collision_.resolution() / 2);
    const double period = 1.0 / sensor_->rateHz();
    // The first check is at the start: a round planned ahead saw the map as it was before the
    // end of the last route.
    double next_check = t0;
    bool completed = true;
    double ts = t0;
    for (; ts < traj.endTime(); ts += period) {
      sense(traj, ts);
      if (revalidate && ts >= next_check) {
        next_check += config_.loop.revalidate_interval_s;
        if (turn_back_ && turn_back_(traj.estimatedPose(ts).position, ts)) {
          spdlog::info("[{:7.1f} s] time left only to get home: route cut short", ts);
          completed = false;
          break;
        }
        fuse();
        const auto blocked = validator.firstBlocked(route, ts - t0, traj.estimatedPose(ts).position);
        if (blocked) {
          spdlog::info("[{:7.1f} s] route blocked at segment {}: replanning", ts, blocked->segment);
          completed = false;
          break;
        }
      }
      // At the last scan at the latest: a lead shorter than the scan period would pass between two.
      if (ahead && (traj.endTime() - ts <= ahead->lead_s || ts + period >= traj.endTime())) {
        fuse();
        const planning::Waypoint& end = route.waypoints.back();
        ahead->start({end.position, end.yaw, traj.endTime()});
        ahead = nullptr;
      }
    }
    const double t_end = completed ? traj.endTime() : ts;
    moveTo(traj.pose(t_end));
    fuse();
    result_.time_s[phase] += pose_.t - t0;
    return completed;
  }

  /// When new scans put the vehicle's own position in collision (an obstacle seen late, within
  /// the safety margin), moves it to the nearest position that is free, along a segment on
  /// which its body (without the margin) touches nothing occupied or unknown. The scans on the
  /// way can close the new position too (cells at a surface flip as beams graze them), so it
  /// moves again from there, a few times. Returns false when it is still not free.
  bool escapeToFreeSpace(double radius) {
    constexpr int kMoves = 4;
    for (int move = 0; move < kMoves && !collision_.isFree(pose_.position); ++move) {
      if (!moveToNearestFree(radius)) return false;
    }
    return collision_.isFree(pose_.position);
  }

  /// One move of escapeToFreeSpace; false when no free position lies within `radius`. It goes
  /// to the nearest position that is free with one map cell to spare where there is one: a
  /// position just free is closed again by the next hits on the surface beside it (a cell a
  /// beam returned from stays occupied, MapParams::pin_after_hit_scans).
  bool moveToNearestFree(double radius) {
    mapping::VehicleShape body = config_.vehicle, spare = config_.vehicle;
    body.safety_margin = 0.0;
    const double step = map_.resolution();
    spare.safety_margin += step;
    const mapping::CollisionModel body_only = collision_.withShape(body);
    const mapping::CollisionModel with_spare = collision_.withShape(spare);
    // Not the position itself: escapeToFreeSpace moves only from a position that is not free.
    const std::vector<Eigen::Vector3d> offsets = planning::latticeOffsets(radius, step);
    const std::array<const mapping::CollisionModel*, 2> targets{&with_spare, &collision_};
    for (const mapping::CollisionModel* target : targets) {
      for (const Eigen::Vector3d& o : offsets) {
        const Eigen::Vector3d p = pose_.position + o;
        if (!target->isFree(p) || !body_only.isSegmentFree(pose_.position, p, step / 2)) continue;
        spdlog::warn("[{:7.1f} s] position no longer free: moving {:.2f} m to free space", pose_.t,
                     o.norm());
        planning::Route route = planning::startRoute(pose_.position, pose_.yaw);
        planning::appendLeg(route, {pose_.position, p}, pose_.yaw, std::nullopt,
                            config_.planning.limits);
        fly(route, "flying", /*revalidate=*/false);
        return true;
      }
    }
    return false;
  }

  /// Hovers for `seconds`, scanning (the vehicle waits for a round's compute).
  void hover(double seconds, const char* phase) {
    if (seconds <= 0.0) return;
    phase_ = phase;
    sim_world::Pose end = pose_;
    end.t += seconds;
    const sim_world::Trajectory traj({pose_, end});
    for (double ts = pose_.t; ts < end.t; ts += 1.0 / sensor_->rateHz()) sense(traj, ts);
    moveTo(end);
    fuse();
    result_.time_s[phase] += seconds;
  }

 private:
  void sense(const sim_world::Trajectory& traj, double ts) {
    const sim_world::SensorScan scan = sensor_->scan(world_, traj, ts, rng_);
    for (const sim_world::Return& r : scan.returns) {
      if (r.hit) {
        batch_.hits.push_back(r.end);
        batch_.hit_origins.push_back(r.origin);
      } else {
        batch_.misses.push_back(r.end);
        batch_.miss_origins.push_back(r.origin);
      }
    }
    coverage_.observe(scan);
    moveTo(traj.pose(ts));
    if (ts - batch_start_ >= config_.loop.scan_batch_s) fuse();
  }

  /// Inserts the sweeps gathered since the last call into the map and the cloud, and brings
  /// the collision model and (where kept) the frontiers up to date: map upkeep, not charged
  /// to a round.
  void fuse() {
    batch_start_ = pose_.t;
    if (batch_.hits.empty() && batch_.misses.empty()) return;
    Stopwatch watch;
    map_.insertScan(batch_);
    cloud_.insert(batch_.hits);
    result_.upkeep_ms["map"] += watch.lap();
    collision_.sync();
    result_.upkeep_ms["collision"] += watch.lap();
    if (keep_frontiers_) {
      frontiers_.update(map_);
      result_.upkeep_ms["frontiers"] += watch.lap();
    }
    batch_ = mapping::Scan{};
    sampleCoverage(false);
  }

  void moveTo(const sim_world::Pose& next) {
    result_.path_length_m += (next.position - pose_.position).norm();
    pose_ = next;
    // Every pose at the sensor rate: retracing home follows these chords, so they must be
    // what was flown (a few cm apart), not a thinned sketch of it.
    if (result_.trajectory.empty() || pose_.t > result_.trajectory.back().t) {
      result_.trajectory.push_back(pose_);
    }
    const bool touching = world_.collides(pose_.position, config_.vehicle.boundingRadius());
    if (touching && !touching_) {
      const bool map_free = collision_.isFree(pose_.position);
      result_.collisions.push_back({pose_.t, pose_.position, phase_, map_free});
      spdlog::error("[{:7.1f} s] COLLISION with the ground truth at ({:.2f}, {:.2f}, {:.2f}) while {}; the map "
                    "called it {}",
                    pose_.t, pose_.position.x(), pose_.position.y(), pose_.position.z(), phase_,
                    map_free ? "free" : "not free");
    }
    touching_ = touching;
  }

  void sampleCoverage(bool force) {
    if (!force && pose_.t - last_coverage_t_ < config_.loop.coverage_interval_s) return;
    last_coverage_t_ = pose_.t;
    if (force || pose_.t - last_volume_t_ >= config_.loop.volume_interval_s) {
      last_volume_t_ = pose_.t;
      volume_ = coverage_.volumetric([&](const Eigen::Vector3d& p) { return map_.isKnown(p); });
    }
    const CoverageSample sample{pose_.t, coverage_.surface(), volume_};
    result_.coverage.add(sample);
    if (progress_) progress_(result_);
  }

  const MissionConfig& config_;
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
  bool touching_ = false;
  std::string phase_ = "take-off";
  TurnBack turn_back_;
};

/// A route of one straight leg (take-off, landing).
planning::Route straightRoute(const sim_world::Pose& from, const Eigen::Vector3d& to,
                              const planning::FlightLimits& lim) {
  planning::Route route = planning::startRoute(from.position, from.yaw);
  planning::appendLeg(route, {from.position, to}, from.yaw, std::nullopt, lim);
  return route;
}

/// How far a retraced path may deviate from the flown poses, m (well inside the safety margin).
constexpr double kRetraceTolerance = 0.02;

/// The polyline through `points` with a vertex only where it turns: each straight run keeps
/// every point within `tolerance` of its chord (so the vehicle does not stop every few cm).
planning::Path straightRuns(const planning::Path& points, double tolerance) {
  if (points.size() < 3) return points;
  planning::Path out{points.front()};
  std::size_t anchor = 0;
  auto chordHolds = [&](std::size_t end) {
    const Eigen::Vector3d a = points[anchor], d = points[end] - a;
    const double len2 = d.squaredNorm();
    for (std::size_t k = anchor + 1; k < end; ++k) {
      const double u = len2 > 0 ? std::clamp((points[k] - a).dot(d) / len2, 0.0, 1.0) : 0.0;
      if ((points[k] - (a + u * d)).norm() > tolerance) return false;
    }
    return true;
  };
  for (std::size_t i = 2; i < points.size(); ++i) {
    if (!chordHolds(i)) {
      anchor = i - 1;
      out.push_back(points[anchor]);
    }
  }
  out.push_back(points.back());
  return out;
}

/// Flies to `above_home` on planned paths, re-validated on the way and replanned when
/// blocked. False when no attempt got there (no path, or each one blocked).
bool flyPlannedHome(Flight& flight, const MissionConfig& config, const Eigen::Vector3d& above_home) {
  const auto arrived = [&] { return (flight.pose().position - above_home).norm() < 0.1; };
  planning::PlanningParams params = config.planning;
  for (int attempt = 0; attempt < 3; ++attempt, params.time_budget_s *= 4) {
    if (arrived()) return true;
    std::optional<planning::Path> path;
    try {
      path = planning::PathPlanner(flight.collision(), params).plan(flight.pose().position, above_home);
    } catch (const std::invalid_argument& e) {
      spdlog::warn("[{:7.1f} s] no path home: {}", flight.t(), e.what());
      return false;
    }
    if (!path) continue;
    planning::Route route = planning::startRoute(flight.pose().position, flight.pose().yaw);
    planning::appendLeg(route, *path, flight.pose().yaw, std::nullopt, config.planning.limits);
    if (flight.fly(route, "return home")) return true;
  }
  return arrived();
}

/// The positions of poses [begin, end), latest first: the way back over that part of the flight.
std::vector<Eigen::Vector3d> wayBack(const std::vector<sim_world::Pose>& poses, std::size_t begin, std::size_t end) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = end; i-- > begin;) out.push_back(poses[i].position);
  return out;
}

/// Flies along `way_back` (flown positions, latest first), every one of which the vehicle has
/// already flown without collision, so it is not re-validated. With `until_path_home`, it
/// stops at the first position (every retrace_step_m) from which a path home is found.
/// Returns how many positions of `way_back` it used.
std::size_t retrace(Flight& flight, const MissionConfig& config, const Eigen::Vector3d& above_home,
                    const std::vector<Eigen::Vector3d>& way_back, bool until_path_home) {
  spdlog::warn("[{:7.1f} s] retracing the flown trajectory {}", flight.t(),
               until_path_home ? "until a path home starts" : "all the way home");
  const planning::PathPlanner planner(flight.collision(), config.planning);
  const bool home_valid = planner.isValid(above_home);
  planning::Path flown{flight.pose().position};
  double since_try = 0.0;
  std::size_t used = 0;
  while (used < way_back.size()) {
    since_try += (way_back[used] - flown.back()).norm();
    flown.push_back(way_back[used++]);
    if (!until_path_home || since_try < config.loop.retrace_step_m) continue;
    since_try = 0.0;
    if (home_valid && planner.isValid(flown.back()) && planner.plan(flown.back(), above_home)) break;
  }
  planning::Route route = planning::startRoute(flight.pose().position, flight.pose().yaw);
  planning::appendLeg(route, straightRuns(flown, kRetraceTolerance), flight.pose().yaw, std::nullopt,
                      config.planning.limits);
  flight.fly(route, "return home", /*revalidate=*/false);
  return used;
}

/// Gets the vehicle to `above_home` without flying anywhere it has not checked: planned paths
/// (re-validated), else back along its own trajectory to where a planned path starts, else
/// (that path blocked too) back over the attempt and along the rest of the trajectory, which
/// ends at home, on the ground.
void returnHome(Flight& flight, const MissionConfig& config, const Eigen::Vector3d& above_home,
                const MissionResult& result) {
  if (flyPlannedHome(flight, config, above_home)) return;
  const std::vector<sim_world::Pose>& poses = result.trajectory;
  const std::vector<Eigen::Vector3d> way_back = wayBack(poses, 0, poses.size());
  const std::size_t used = retrace(flight, config, above_home, way_back, /*until_path_home=*/true);
  const std::size_t retraced = poses.size();
  if (flyPlannedHome(flight, config, above_home)) return;
  std::vector<Eigen::Vector3d> rest = wayBack(poses, retraced, poses.size());
  rest.insert(rest.end(), way_back.begin() + static_cast<std::ptrdiff_t>(used), way_back.end());
  retrace(flight, config, above_home, rest, /*until_path_home=*/false);
}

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
  ExplorationRun(const MissionConfig& config, const std::string& planner, const sim_world::World& world,
                 const sim_world::Start& start, mapping::OccupancyMap& map, mapping::FusedCloud& cloud,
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
    };
  }
  ExplorationRun(const ExplorationRun&) = delete;  // plan_ahead_ and flight_ point into this one
  ExplorationRun& operator=(const ExplorationRun&) = delete;

  MissionResult run(const std::optional<MissionSnapshot>& resume, const CheckpointSink& checkpoint) {
    if (resume) {
      resumeFrom(*resume);
    } else {
      takeOffAndScan();
    }
    flight_.setTurnBack([this](const Eigen::Vector3d& p, double t) { return onlyTimeToGetHome(p, t); });
    next_checkpoint_t_ = flight_.t() + config_.loop.checkpoint_interval_s;
    while (result_.termination.empty()) {
      result_.termination = stopRule();
      if (!result_.termination.empty()) break;
      checkpointIfDue(checkpoint);
      result_.termination = exploreRound();
    }
    spdlog::info("[{:7.1f} s] exploration ends: {}", flight_.t(), result_.termination);
    returnAndLand();
    return std::move(result_);
  }

 private:
  static MissionResult named(const std::string& planner, const std::string& world, std::uint64_t seed) {
    MissionResult r;
    r.planner = planner;
    r.world = world;
    r.seed = seed;
    return r;
  }

  void enter(MissionPhase phase) const {
    spdlog::info("[{:7.1f} s] {} (surface coverage {:.1f}%)", flight_.t(), toString(phase),
                 100.0 * result_.coverage.last().surface);
  }

  void takeOffAndScan() {
    const planning::FlightLimits& lim = config_.planning.limits;
    // The take-off column is clear (sim_world::freeStart checked it against the ground truth,
    // as the operator would look), though the downward scanner sees it only from above: the
    // climb is not re-validated.
    enter(MissionPhase::TakeOff);
    flight_.fly(straightRoute(flight_.pose(), above_home_, lim), "take-off",
                /*revalidate=*/false);
    // The downward scanner never sees the space the vehicle climbed into: it stays free.
    flight_.collision().setFreeBubble(above_home_, bubble_m_);
    enter(MissionPhase::InitialScan);
    planning::Route turn = planning::startRoute(flight_.pose().position, flight_.pose().yaw);
    planning::appendTurnInPlace(turn, 2.0 * M_PI, lim);
    flight_.fly(turn, "initial scan");
  }

  void resumeFrom(const MissionSnapshot& snapshot) {
    result_ = snapshot.result;
    flight_.resume(snapshot);
    flight_.collision().setFreeBubble(above_home_, bubble_m_);
    failures_ = snapshot.empty_rounds;
    spdlog::info("[{:7.1f} s] resumed after round {} (surface coverage {:.1f}%)", flight_.t(), result_.rounds,
                 100.0 * result_.coverage.last().surface);
  }

  /// Time to get home from p and land, with the straight line as a lower bound of the path.
  double timeHome(const Eigen::Vector3d& p) const {
    const planning::FlightLimits& lim = config_.planning.limits;
    return planning::segmentFlightTime((p - above_home_).norm() * config_.loop.home_path_factor, lim) +
           planning::segmentFlightTime(mp_.takeoff_altitude_m, lim);
  }

  /// The budget rule, between rounds and along every route: only the way home is left.
  bool onlyTimeToGetHome(const Eigen::Vector3d& p, double t) const {
    return mp_.flight_time_budget_s - mp_.reserve_s - t <= timeHome(p);
  }

  /// Why exploration ends before the next round; empty while it goes on.
  std::string stopRule() const {
    if (result_.coverage.last().surface >= mp_.coverage_target) return "coverage target reached";
    if (onlyTimeToGetHome(flight_.pose().position, flight_.t())) return "flight-time budget";
    if (result_.rounds >= mp_.max_rounds && !ahead_) return "round limit";
    return {};
  }

  void checkpointIfDue(const CheckpointSink& checkpoint) {
    if (!checkpoint || config_.loop.checkpoint_interval_s <= 0 || flight_.t() < next_checkpoint_t_) return;
    next_checkpoint_t_ = flight_.t() + config_.loop.checkpoint_interval_s;
    MissionSnapshot snapshot{result_, flight_.coverage().coveredSamples(), failures_};
    snapshot.result.flight_time_s = flight_.t();
    if (ahead_) ++snapshot.result.rounds_discarded;  // a resumed run plans that round again
    checkpoint(snapshot);
  }

  /// Where a route goes, for the log: what it flies to and where it ends.
  static std::string destination(const StrategyPlan& plan) {
    if (plan.empty()) return "";
    const Eigen::Vector3d& end = plan.route.waypoints.back().position;
    return fmt::format("; to {} at ({:.1f}, {:.1f}, {:.1f})", plan.goal, end.x(), end.y(), end.z());
  }

  /// The strategy's decision from `from`, with its compute time recorded.
  Round planRound(const VehicleState& from, const char* when) {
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
    ++result_.rounds_by_goal[round.plan.empty() ? "none" : round.plan.goal];
    for (const auto& [stage, stage_ms] : round.plan.compute_ms) result_.compute_ms[stage] += stage_ms;
    spdlog::info("[{:7.1f} s] round {}{}: {}{} ({:.0f} ms)", flight_.t(), result_.rounds, when, round.plan.note,
                 destination(round.plan), round.ms);
    return round;
  }

  void discardAhead() {
    if (!ahead_) return;
    strategy_->forgetLatestPlan();  // no round is planned between it and its discard
    ++result_.rounds_discarded;
    ahead_.reset();
  }

  /// The round planned while the last route was flown, from where it ends (its compute time
  /// overlapped the flight; the vehicle waits only for what is left of it), else a new one.
  Round nextRound() {
    if (!ahead_) return planRound({flight_.pose().position, flight_.pose().yaw, flight_.t()}, "");
    Round round = std::move(*ahead_);
    ahead_.reset();
    return round;
  }

  /// One round and the flight of its route; why exploration ends, or empty.
  std::string exploreRound() {
    enter(MissionPhase::Plan);
    const Eigen::Vector3d before_escape = flight_.pose().position;
    if (!flight_.escapeToFreeSpace(config_.loop.escape_radius_m)) return "stuck: no free space within reach";
    if (flight_.pose().position != before_escape) discardAhead();  // it starts where the vehicle no longer is
    const Round round = nextRound();
    flight_.hover(round.started_t + round.ms / 1000.0 - flight_.t(), "waiting for rounds");
    const StrategyPlan& plan = round.plan;
    if (!plan.viewpoints.empty()) result_.last_viewpoints = plan.viewpoints;
    if (plan.empty()) {
      return ++failures_ >= config_.loop.max_empty_rounds ? "no gain left: " + plan.note : std::string();
    }
    failures_ = 0;
    result_.last_route = plan.route;
    enter(MissionPhase::Fly);
    plan_ahead_.lead_s = config_.loop.plan_ahead_factor * round.ms / 1000.0;
    const bool may_plan_ahead = config_.loop.plan_ahead_factor > 0.0 && result_.rounds < mp_.max_rounds;
    if (!flight_.fly(plan.route, "flying", /*revalidate=*/true, may_plan_ahead ? &plan_ahead_ : nullptr)) {
      discardAhead();  // the route did not end where the round was planned from
      if (!onlyTimeToGetHome(flight_.pose().position, flight_.t())) ++result_.replans;  // blocked, not cut short by the budget
    }
    return {};
  }

  void returnAndLand() {
    enter(MissionPhase::ReturnHome);
    flight_.setTurnBack({});  // the way home is what the reserve is kept for
    flight_.escapeToFreeSpace(config_.loop.escape_radius_m);
    returnHome(flight_, config_, above_home_, result_);
    enter(MissionPhase::Land);
    // The last metre meets the ground within the safety margin: landing is not re-validated
    // (the vehicle descends the column it took off from).
    flight_.fly(straightRoute(flight_.pose(), home_, config_.planning.limits), "landing",
                /*revalidate=*/false);
    result_.landed_home = (flight_.pose().position - home_).norm() < 0.5;
    result_.flight_time_s = flight_.t();
    result_.backend = strategy_->backend();
    enter(MissionPhase::Done);
  }

  const MissionConfig& config_;
  const MissionParams& mp_;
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
  double next_checkpoint_t_ = 0.0;
};

}  // namespace

ExplorationMission::ExplorationMission(MissionConfig config, sim_world::World world,
                                       std::string planner)
    : config_(std::move(config)),
      world_(std::move(world)),
      planner_(std::move(planner)),
      map_(config_.map),
      cloud_(config_.map),
      start_(checkedStart(world_, config_)) {
  config_.planning.box_min = world_.box().min();
  config_.planning.box_max = world_.box().max();
}

void ExplorationMission::resumeFrom(MissionSnapshot snapshot, mapping::OccupancyMap map,
                                    const std::vector<Eigen::Vector3f>& cloud) {
  if (snapshot.result.trajectory.empty()) throw std::invalid_argument("a snapshot without a trajectory cannot be resumed");
  map_ = std::move(map);
  cloud_ = mapping::FusedCloud(config_.map);
  cloud_.insert(cloud);
  resume_ = std::move(snapshot);
}

MissionResult ExplorationMission::run(const MissionProgress& progress, const CheckpointSink& checkpoint) {
  ExplorationRun run(config_, planner_, world_, start_, map_, cloud_, progress);
  return run.run(resume_, checkpoint);
}

}  // namespace mission
