#include "mission/flight.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <stdexcept>
#include <vector>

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

sim_world::VehicleParams vehicleParams(const config::MissionConfig& c) {
  sim_world::VehicleParams v = c.localisation;
  v.vmax = c.planning.limits.vmax;
  v.amax = c.planning.limits.amax;
  v.yaw_rate = c.planning.limits.yaw_rate;
  return v;
}

}  // namespace

Flight::Flight(const config::MissionConfig& config, const sim_world::World& world,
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
  pose_.position = world.homePosition() +
                   Eigen::Vector3d(0, 0, config.vehicle.boundingRadius() + kGroundClearance);
  collision_.setFreeBubble(pose_.position, config.loop.free_bubble_radius_m);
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
  touching_ = false;
}

bool Flight::fly(const planning::Route& route, const char* phase, bool revalidate,
                 const RoundAhead* ahead) {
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
  double next_check = t0, next_replan_check = t0;
  bool completed = true;
  // Where the route ends: its last waypoint, or an earlier one where the strategy asked to
  // plan again.
  std::size_t stop = route.waypoints.size() - 1;
  double t_stop = traj.endTime();
  const bool plans_ahead = ahead != nullptr;
  double ts = t0;
  for (; ts < t_stop; ts += period) {
    sense(traj, ts);
    const bool planning_ahead = plans_ahead && !ahead;
    if (revalidate && replan_due_ && !planning_ahead && stop + 1 == route.waypoints.size() && ts >= next_replan_check) {
      next_replan_check += config_.loop.scan_batch_s;
      const sim_world::Pose now = traj.estimatedPose(ts);
      if (replan_due_({now.position, now.yaw, ts}, ts - t0)) {
        std::size_t next = 1;
        while (next < stop && t0 + route.waypoints[next].t <= ts) ++next;
        if (next < stop) {
          stop = next;
          t_stop = t0 + route.waypoints[next].t;
          ++result_.replans_asked;
          spdlog::info("[{:7.1f} s] the strategy plans again: route ends at waypoint {}", ts, next);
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
    if (ahead && (t_stop - ts <= ahead->lead_s || ts + period >= t_stop)) {
      fuse();
      const planning::Waypoint& end = route.waypoints[stop];
      ahead->start({end.position, end.yaw, t_stop});
      ahead = nullptr;
    }
  }
  const double t_end = completed ? t_stop : ts;
  moveTo(traj.pose(t_end));
  fuse();
  result_.time_s[phase] += pose_.t - t0;
  return completed;
}

bool Flight::escapeToFreeSpace(double radius) {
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
  phase_ = phase;
  sim_world::Pose end = pose_;
  end.t += seconds;
  const sim_world::Trajectory traj({pose_, end});
  for (double ts = pose_.t; ts < end.t; ts += 1.0 / sensor_->rateHz()) sense(traj, ts);
  moveTo(end);
  fuse();
  result_.time_s[phase] += seconds;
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
  const CoverageSample sample{pose_.t, coverage_.surface(), volume_};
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
