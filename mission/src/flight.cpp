#include "mission/flight.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <limits>
#include <stdexcept>
#include <vector>

#include "kinematics/speed_profile.hpp"
#include "planning/path_planner.hpp"
#include "planning/route_planner.hpp"
#include "planning/route_validator.hpp"
#include "planning/trajectory.hpp"
#include "stopwatch.hpp"

namespace mission {

namespace {

std::unique_ptr<sim_world::Sensor> makeSensor(const config::MissionConfig& c) {
  switch (c.mission.sensor) {
    case config::SensorKind::Hokuyo2D:
      return std::make_unique<sim_world::Hokuyo2D>(c.hokuyo);
    case config::SensorKind::Lidar3D:
      return std::make_unique<sim_world::SpinningLidar>(c.lidar);
    case config::SensorKind::DepthCamera:
      return std::make_unique<sim_world::DepthCamera>(c.camera);
  }
  throw std::invalid_argument("unknown sensor kind");
}

/// The state at the end of `route` (waypoint `stop`, at t_stop): with fly-through, its velocity
/// is along the last segment at the speed the vehicle reaches it with, flying straight on.
VehicleState endState(const planning::Route& route, std::size_t stop, double t_stop, const planning::FlightLimits& lim) {
  const planning::Waypoint& end = route.waypoints[stop];
  VehicleState state{end.position, end.yaw, t_stop};
  if (!lim.fly_through || stop == 0) return state;  // it stops there
  const Eigen::Vector3d arrival = end.position - route.waypoints[stop - 1].position;
  if (!arrival.isZero() && end.sweep == 0.0) {
    const double reach = kinematics::SpeedProfile::fastestReachable(arrival.norm(), route.waypoints[stop - 1].speed,
                                                                     {lim.vmax, lim.amax});
    state.velocity = arrival.normalized() * reach;
  }
  return state;
}

/// Seconds the vehicle takes to stop from its speed `t` s into `route`, with fly-through; 0
/// without (the round ahead is then planned as before, `lead_s` before the end).
double brakingTime(const planning::Route& route, double t, const planning::FlightLimits& lim) {
  return lim.fly_through ? planning::sampleRoute(route, t, lim).velocity.norm() / lim.amax : 0.0;
}

sim_world::VehicleParams vehicleParams(const config::MissionConfig& c) {
  sim_world::VehicleParams v = c.localisation;
  v.vmax = c.planning.limits.vmax;
  v.amax = c.planning.limits.amax;
  v.yaw_rate = c.planning.limits.yaw_rate;
  return v;
}

}  // namespace

Flight::Flight(const config::MissionConfig& config, const sim_world::World& world, const sim_world::Start& start,
               mapping::OccupancyMap& map, mapping::FusedCloud& cloud, MissionResult& result,
               const MissionProgress& progress, bool keep_frontiers)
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

void Flight::resume(const MissionSnapshot& snapshot) {
  pose_ = snapshot.result.trajectory.back();
  coverage_.markCovered(snapshot.covered);
  collision_.sync();
  if (keep_frontiers_) frontiers_.update(map_);
  rng_.seed(static_cast<std::mt19937::result_type>(config_.mission.seed * 7919u +
                                                   snapshot.result.rounds));
  batch_start_ = last_coverage_t_ = last_volume_t_ = pose_.t;
  volume_ = snapshot.result.coverage.last().volume;
  const CoverageSample last = snapshot.result.coverage.last();
  ground_s_ = last.t - last.flight_t;  // the ground time stands still in the air
  touching_ = false;
}

sim_world::Trajectory Flight::trajectoryOf(const planning::Route& route) {
  std::vector<sim_world::TimedWaypoint> legs;
  for (std::size_t i = 1; i < route.waypoints.size(); ++i) {
    const planning::Waypoint& w = route.waypoints[i];
    legs.push_back({w.position, w.yaw, w.t, w.sweep, w.speed});
  }
  return vehicle_.fly(pose_, legs, rng_(), route.waypoints.front().speed);
}

planning::Route Flight::flyingOnInto(const planning::Route& route) {
  if (!carried_) return route;
  const Carried carried = std::move(*carried_);
  carried_.reset();
  constexpr double kSamePoint = 1e-9;  // m
  const Eigen::Vector3d& end = carried.route.waypoints[carried.last].position;
  if (route.waypoints.size() >= 2 && (route.waypoints.front().position - end).norm() < kSamePoint) {
    if (std::optional<planning::Route> joined =
            planning::continueRoute(carried.route, carried.t, carried.last, &route, config_.planning.limits)) {
      ++result_.route_joins;
      return *std::move(joined);
    }
  }
  carried_ = carried;
  settle();
  return route;
}

void Flight::settle() {
  if (!carried_) return;
  const Carried carried = std::move(*carried_);
  carried_.reset();
  // It could stop there before it flew on (its route ended there), so it still can.
  const std::optional<planning::Route> rest =
      planning::continueRoute(carried.route, carried.t, carried.last, nullptr, config_.planning.limits);
  if (!rest) throw std::logic_error("mission::Flight: the vehicle cannot stop where its route ended");
  fly(*rest, "flying");
}

bool Flight::fly(const planning::Route& planned, const char* phase, bool revalidate,
                 const RoundAhead* ahead) {
  const planning::FlightLimits& lim = config_.planning.limits;
  planning::Route route = flyingOnInto(planned);
  if (route.waypoints.size() < 2) return true;
  // Joined, the route's waypoints up to this one are the last route's: the rest was planned a
  // moment ago from there.
  const std::size_t junction = route.waypoints.size() - planned.waypoints.size();
  phase_ = phase;
  const double t_start = pose_.t;
  double t0 = t_start;  // where `route`'s times count from
  sim_world::Trajectory traj = trajectoryOf(route);
  const planning::RouteValidator validator(collision_, collision_.resolution() / 2);
  const double period = 1.0 / sensor_->rateHz();
  // The first check is at the start: a round planned ahead saw the map as it was before the
  // end of the last route.
  double next_check = t0, next_replan_check = t0;
  bool completed = true, cut = false;
  // Where the route ends: its last waypoint, or (rest to rest) an earlier one where the
  // strategy asked to plan again; with fly-through, a cut route is re-timed to end there.
  std::size_t stop = route.waypoints.size() - 1;
  double t_stop = traj.endTime();
  // When the round planned ahead has a route to fly on into (fly-through).
  double ready_t = std::numeric_limits<double>::infinity();
  const bool plans_ahead = ahead != nullptr;
  double ts = t0;
  for (; ts < t_stop; ts += period) {
    sense(traj, ts);
    const bool planning_ahead = plans_ahead && !ahead;
    if (revalidate && replan_due_ && !planning_ahead && !cut && ts >= next_replan_check) {
      next_replan_check += config_.loop.scan_batch_s;
      const sim_world::Pose now = traj.estimatedPose(ts);
      const Eigen::Vector3d velocity = planning::sampleRoute(route, ts - t0, lim).velocity;
      if (replan_due_({now.position, now.yaw, ts, velocity}, ts - t_start)) {
        std::size_t next = 1;
        while (next < stop && t0 + route.waypoints[next].t <= ts) ++next;
        // The first waypoint ahead it can stop at: at rest there anyway, or braking in time.
        // Not the junction or before: that would drop the route just planned from there on a
        // newer map and stop where the join was to fly on (outdoors, where a route is one
        // straight leg, every joined route was cut so: 3x the rounds, a 1.4x longer path).
        std::optional<planning::Route> cut_route;
        for (std::size_t at = std::max(next, junction + 1); lim.fly_through && at < stop && !cut_route; ++at)
          cut_route = planning::continueRoute(route, ts - t0, at, nullptr, lim);
        if (lim.fly_through ? cut_route.has_value() : next < stop) {
          cut = true;
          if (cut_route) {
            route = *std::move(cut_route);
            t0 = ts;
            traj = trajectoryOf(route);
            stop = route.waypoints.size() - 1;
            t_stop = traj.endTime();
          } else {
            stop = next;
            t_stop = t0 + route.waypoints[next].t;
          }
          ++result_.replans_asked;
          spdlog::info("[{:7.1f} s] the strategy plans again: route ends at ({:.1f}, {:.1f}, {:.1f})", ts,
                       route.waypoints[stop].position.x(), route.waypoints[stop].position.y(),
                       route.waypoints[stop].position.z());
        } else {
          next_replan_check = t_stop;  // the route ends at its next waypoint anyway
        }
      }
    }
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
    // Flying through, the lead runs to where the vehicle must start braking for the end, so
    // that the next route can be joined while it still has its speed.
    if (ahead && (t_stop - ts <= ahead->lead_s + brakingTime(route, ts - t0, lim) || ts + period >= t_stop)) {
      fuse();
      ready_t = ahead->start(endState(route, stop, t_stop, lim));
      ahead = nullptr;
    }
    if (lim.fly_through && ts >= ready_t && ts + period < t_stop) {
      carried_ = Carried{route, ts - t0, stop};
      break;
    }
  }
  const double t_end = completed && !carried_ ? t_stop : ts;
  moveTo(traj.pose(t_end));
  fuse();
  result_.time_s[phase] += pose_.t - t_start;
  return completed;
}

bool Flight::escapeToFreeSpace(double radius) {
  if (collision_.isFree(pose_.position)) return true;
  settle();
  constexpr int kMoves = 4;
  for (int move = 0; move < kMoves && !collision_.isFree(pose_.position); ++move) {
    if (!moveToNearestFree(radius)) return false;
  }
  return collision_.isFree(pose_.position);
}

bool Flight::moveToNearestFree(double radius) {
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

void Flight::hover(double seconds, const char* phase) {
  if (seconds <= 0.0) return;
  settle();
  phase_ = phase;
  sim_world::Pose end = pose_;
  end.t += seconds;
  const sim_world::Trajectory traj({pose_, end});
  for (double ts = pose_.t; ts < end.t; ts += 1.0 / sensor_->rateHz()) sense(traj, ts);
  moveTo(end);
  fuse();
  result_.time_s[phase] += seconds;
}

void Flight::waitOnGround(double seconds, const char* phase) {
  if (seconds <= 0.0) return;
  settle();
  fuse();
  sim_world::Pose end = pose_;
  end.t += seconds;
  moveTo(end);
  ground_s_ += seconds;
  result_.time_s[phase] += seconds;
  sampleCoverage(true);
}

void Flight::sense(const sim_world::Trajectory& traj, double ts) {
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

void Flight::fuse() {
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

void Flight::moveTo(const sim_world::Pose& next) {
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
    spdlog::error(
        "[{:7.1f} s] COLLISION with the ground truth at ({:.2f}, {:.2f}, {:.2f}) while {}; the map "
        "called it {}",
        pose_.t, pose_.position.x(), pose_.position.y(), pose_.position.z(), phase_,
        map_free ? "free" : "not free");
  }
  touching_ = touching;
}

void Flight::sampleCoverage(bool force) {
  if (!force && pose_.t - last_coverage_t_ < config_.loop.coverage_interval_s) return;
  last_coverage_t_ = pose_.t;
  if (force || pose_.t - last_volume_t_ >= config_.loop.volume_interval_s) {
    last_volume_t_ = pose_.t;
    volume_ = coverage_.volumetric([&](const Eigen::Vector3d& p) { return map_.isKnown(p); });
  }
  const CoverageSample sample{pose_.t, coverage_.surface(), volume_, flightTime()};
  result_.coverage.add(sample);
  if (progress_) progress_(result_);
}

/// A route of one straight leg (take-off, landing).
planning::Route straightRoute(const sim_world::Pose& from, const Eigen::Vector3d& to,
                              const planning::FlightLimits& lim) {
  planning::Route route = planning::startRoute(from.position, from.yaw);
  planning::appendLeg(route, {from.position, to}, from.yaw, std::nullopt, lim);
  return route;
}

}  // namespace mission
