#include "flight_plan/flight_planning.hpp"

#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mapping/cloud_io.hpp"
#include "mapping/fused_cloud.hpp"
#include "file_formats/atomic_file.hpp"
#include "planning/route_json.hpp"
#include "report/progress.hpp"
#include "report/report.hpp"
#include "file_formats/number_text.hpp"
#include "planning/route_json.hpp"
#include "planning/route_planner.hpp"
#include "planning/route_validator.hpp"
#include "planning/trajectory.hpp"
#include "flight_plan/sorties.hpp"

namespace flight_plan {

namespace {
using file_formats::formatNumber;

std::string describe(const Eigen::Vector3d& p) {
  return "(" + formatNumber(p.x()) + ", " + formatNumber(p.y()) + ", " + formatNumber(p.z()) + ")";
}

std::string describe(const Eigen::AlignedBox3d& box) {
  return "min " + describe(box.min()) + ", max " + describe(box.max());
}

void requireSolidBox(const Eigen::AlignedBox3d& box) {
  if (!box.min().allFinite() || !box.max().allFinite() || (box.sizes().array() <= 0.0).any()) {
    throw std::invalid_argument("the box is inverted or flat (every max must exceed its min): " +
                                describe(box));
  }
}

/// The cloud's bounds, wider by the margin on every side and below, with headroom above.
Eigen::AlignedBox3d derivedBox(const std::vector<Eigen::Vector3f>& points, double margin,
                               double ceiling) {
  if (!(margin > 0.0)) throw std::invalid_argument("box_margin_m must be > 0, got " + formatNumber(margin));
  if (!(ceiling > 0.0)) throw std::invalid_argument("ceiling_m must be > 0, got " + formatNumber(ceiling));
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3f& p : points) box.extend(p.cast<double>());
  box.min() -= Eigen::Vector3d::Constant(margin);
  box.max() += Eigen::Vector3d(margin, margin, ceiling);
  return box;
}

/// Height of the highest point within `radius` of `xy` and not above `below`; nullopt if none.
std::optional<double> highestPointNear(const std::vector<Eigen::Vector3f>& points,
                                       const Eigen::Vector2d& xy, double radius, double below) {
  std::optional<double> top;
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3d q = p.cast<double>();
    if ((q.head<2>() - xy).norm() <= radius && q.z() <= below && (!top || q.z() > *top)) top = q.z();
  }
  return top;
}

/// Where the ground is taken to be under a column without points: the cloud's lowest point.
double lowestPoint(const std::vector<Eigen::Vector3f>& points) {
  double low = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3f& p : points) low = std::min(low, static_cast<double>(p.z()));
  return low;
}

/// Above the box's minimum corner, inset by the vehicle's footprint, take-off altitude over
/// the highest point in that column (kept under the ceiling).
Eigen::Vector3d defaultStart(const std::vector<Eigen::Vector3f>& points, const Eigen::AlignedBox3d& box,
                             const config::MissionConfig& config) {
  const Eigen::Vector3d half = config.vehicle.inflatedHalfExtents();
  const double inset = half.head<2>().maxCoeff() + 0.5;
  const Eigen::Vector2d xy = box.min().head<2>() + Eigen::Vector2d::Constant(inset);
  const double ground = highestPointNear(points, xy, inset, box.max().z()).value_or(lowestPoint(points));
  const double z = std::min(ground + config.mission.takeoff_altitude_m, box.max().z() - half.z() - 0.1);
  return {xy.x(), xy.y(), z};
}

/// The vehicle's flight, rest to rest, straight down or up between home and start, s.
double verticalTime(const Eigen::Vector3d& start, const Eigen::Vector3d& home,
                    const planning::FlightLimits& limits) {
  return planning::segmentFlightTime(std::abs(start.z() - home.z()), limits);
}

double holdsTime(const planning::Route& route, double hold_s) {
  double t = 0.0;
  for (const planning::Waypoint& w : route.waypoints) t += w.nbv_rank ? hold_s : 0.0;
  return t;
}

/// Appends the way back to the start; std::runtime_error if no path is found.
void appendLegHome(planning::RoutePlan& plan, const planning::PathPlanner& planner,
                   const Eigen::Vector3d& start, double start_yaw) {
  const Eigen::Vector3d last = plan.route.waypoints.back().position;
  if ((last - start).norm() < 1e-6) return;
  const std::optional<planning::Path> path = planner.plan(last, start);
  if (!path) {
    throw std::runtime_error("no collision-free path from the last NBV " + describe(last) +
                             " back to the start " + describe(start));
  }
  planning::appendLeg(plan.route, *path, start_yaw, std::nullopt, planner.params().limits);
}

const nbv::Viewpoint& leastValuable(const std::vector<nbv::Viewpoint>& views, const std::vector<int>& order) {
  const nbv::Viewpoint* worst = nullptr;
  for (const nbv::Viewpoint& v : views) {
    if (std::find(order.begin(), order.end(), v.rank) == order.end()) continue;
    if (!worst || v.gain < worst->gain) worst = &v;
  }
  return *worst;
}

std::string seconds(double s) { return formatNumber(std::round(s * 10.0) / 10.0) + " s"; }

/// Routes NBVs from the start and back to it, with their flight time (NBV holds included).
class RoundTrips {
 public:
  RoundTrips(const mapping::CollisionModel& model, const Eigen::Vector3d& start, const config::MissionConfig& config)
      : model_(model), start_(start), config_(config), planner_(model, config.planning) {}

  struct Trip {
    planning::RoutePlan plan;
    double time = 0.0;  ///< route + holds, s
  };

  /// An empty order: none of `views` can be reached.
  Trip plan(const std::vector<nbv::Viewpoint>& views) const {
    Trip trip{planning::planRoute(model_, start_, 0.0, views, config_.planning), 0.0};
    if (trip.plan.order.empty()) return trip;
    // The view sweep the closed loop flies at each goal, here in place at every NBV.
    trip.plan.route = planning::withTurnsAtViews(trip.plan.route, config_.particle.view_sweep_deg * M_PI / 180.0,
                                                 config_.planning.limits);
    appendLegHome(trip.plan, planner_, start_, 0.0);
    trip.time = trip.plan.route.flight_time_s + holdsTime(trip.plan.route, config_.flight_export.nbv_hold_s);
    return trip;
  }

 private:
  const mapping::CollisionModel& model_;
  Eigen::Vector3d start_;
  const config::MissionConfig& config_;
  planning::PathPlanner planner_;
};

void recordPlanningDrops(const RoundTrips::Trip& trip, const std::vector<nbv::Viewpoint>& views,
                         std::vector<DroppedView>& dropped) {
  for (const planning::DroppedNbv& d : trip.plan.dropped) {
    const auto v = std::find_if(views.begin(), views.end(), [&](const nbv::Viewpoint& x) { return x.rank == d.rank; });
    dropped.push_back({d.rank, v == views.end() ? 0.0 : v->gain, d.reason});
  }
}

/// When even the most valuable NBV alone is over the budget: the most valuable of the others
/// that fits alone, else the error that the budget reaches none.
planning::RoutePlan bestSingleUnderBudget(const RoundTrips& trips, const RoundTrips::Trip& over,
                                          std::vector<nbv::Viewpoint> all, const config::MissionConfig& config,
                                          double budget_s, std::vector<DroppedView>& dropped) {
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.gain > b.gain; });
  double cheapest = over.time;
  for (const nbv::Viewpoint& v : all) {
    if (v.rank == over.plan.order.front()) continue;
    const RoundTrips::Trip trip = trips.plan({v});
    if (trip.plan.order.empty()) continue;
    cheapest = std::min(cheapest, trip.time);
    if (trip.time > budget_s) continue;
    dropped.erase(std::remove_if(dropped.begin(), dropped.end(), [&](const DroppedView& d) { return d.rank == v.rank; }),
                  dropped.end());
    const auto first = std::find_if(all.begin(), all.end(), [&](const auto& x) { return x.rank == over.plan.order.front(); });
    dropped.push_back({first->rank, first->gain, "over budget: alone it takes " + seconds(over.time) + " of the " +
                                                     seconds(budget_s) + " allowed"});
    return trip.plan;
  }
  throw std::invalid_argument("mission.flight_time_budget_s " + formatNumber(config.mission.flight_time_budget_s) +
                              " s is too short to reach any NBV: the cheapest flight to one and back takes " +
                              seconds(cheapest) + " of route, but only " + seconds(budget_s) +
                              " remain after mission.reserve_s, take-off and landing");
}

/// Routes the NBVs from the start and back; drops the least valuable while the route is over
/// the budget. `dropped` gets planning's reasons and the budget's.
planning::RoutePlan routeUnderBudget(const mapping::CollisionModel& model, const Eigen::Vector3d& start,
                                     const std::vector<nbv::Viewpoint>& all, const config::MissionConfig& config,
                                     double budget_s, std::vector<DroppedView>& dropped) {
  const RoundTrips trips(model, start, config);
  std::vector<nbv::Viewpoint> views = all;
  for (;;) {
    RoundTrips::Trip trip = trips.plan(views);
    if (trip.plan.order.empty()) {
      std::string reasons;
      for (const planning::DroppedNbv& d : trip.plan.dropped) reasons += "; NBV " + std::to_string(d.rank) + ": " + d.reason;
      throw std::runtime_error("no NBV can be reached from the start " + describe(start) + reasons);
    }
    if (trip.time <= budget_s) {
      recordPlanningDrops(trip, views, dropped);
      return std::move(trip.plan);
    }
    if (trip.plan.order.size() == 1) return bestSingleUnderBudget(trips, trip, all, config, budget_s, dropped);
    const nbv::Viewpoint worst = leastValuable(views, trip.plan.order);
    dropped.push_back({worst.rank, worst.gain,
                       "over budget: the route of " + std::to_string(trip.plan.order.size()) + " NBVs takes " +
                           seconds(trip.time) + " of the " + seconds(budget_s) + " allowed; this one gains least"});
    spdlog::info("plan: dropping NBV {} ({})", worst.rank, dropped.back().reason);
    views.erase(std::remove_if(views.begin(), views.end(), [&](const nbv::Viewpoint& v) { return v.rank == worst.rank; }),
                views.end());
  }
}

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string unknownPolicyNote(const mapping::VehicleShape& vehicle) {
  return "optimistic: a recorded cloud has no sensor origins, so no space is known free; "
         "unknown space counts as free and the vehicle's safety margin of " +
         formatNumber(vehicle.safety_margin) + " m keeps the clearance from the points";
}
std::string frameMapping(const CloudFrame& f, bool georeferenced) {
  if (georeferenced) {
    return "each point through PROJ (" + f.transformation + ") to WGS-84 latitude and longitude, its height in " +
           "metres of its datum, then into the ENU frame tangent at the origin (GeographicLib LocalCartesian)";
  }
  return "local = file coordinates - file_origin (the file's own frame, moved to keep float precision)";
}

/// One sentence for the map viewers' exports: where the local frame lies.
std::string frameNote(const CloudFrame& f) {
  std::string note = "Local ENU frame origin at file coordinates " + describe(f.file_origin);
  if (!f.crs.empty()) note += " of CRS " + f.crs + " (" + f.crs_source + ", to WGS 84 by " + f.transformation + ")";
  return note + "; heights in the datum: " + f.vertical_datum + ".";
}

/// The process's CPU time (user and system, all threads), s.
double cpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) + 1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

/// Logs each stage of a plan with its wall and CPU time as it ends (on a shared machine the
/// CPU time is the figure that does not depend on the others' load; CPU over wall near the
/// core count says the stage used them all), and keeps them (PlannedFlight::stage_s, stage_cpu_s).
class StageClock {
 public:
  explicit StageClock(PlannedFlight& out) : out_(out) {}
  void done(const char* stage) {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count(), cpu = cpuSeconds();
    out_.stage_s.emplace_back(stage, s);
    out_.stage_cpu_s.emplace_back(stage, cpu - last_cpu_);
    spdlog::info("plan: stage {} took {:.1f} s (CPU {:.1f} s)", stage, s, cpu - last_cpu_);
    last_ = now;
    last_cpu_ = cpu;
  }

 private:
  PlannedFlight& out_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  double last_cpu_ = cpuSeconds();
};

/// Refuses, before reading it, a cloud whose points would not fit the host's memory.
void requireMemoryForCloud(const std::string& path) {
  const std::uint64_t points = mapping::cloudPointBound(path);
  const double need = double(points) * double(kPlanBytesPerPoint);
  const std::size_t free = nbv::availableHostMemory();
  if (free == 0 || need <= double(free)) return;
  throw std::runtime_error(path + ": its " + std::to_string(points) + " points need about " +
                           std::to_string(std::llround(need / 1048576.0)) + " MiB to plan (" +
                           std::to_string(kPlanBytesPerPoint) + " bytes a point: the cloud while it is read, the map, "
                           "the collider cloud) but the host has " + std::to_string(free / 1048576) +
                           " MiB available: split or thin the cloud (--bbox crops only after reading it all)");
}

/// The cloud in the plan's local ENU frame, and how file coordinates map to it.
class LocalCloud {
 public:
  explicit LocalCloud(const PlanRequest& request) {
    mapping::LoadedCloud cloud = mapping::loadCloud(
        request.cloud, request.crs ? mapping::FileFrame::Georeferenced : mapping::FileFrame::Auto);
    shift_ = cloud.shift;
    frame_.file_origin = cloud.shift;
    const std::string crs = request.crs.value_or(cloud.crs.definition);
    if (!crs.empty()) {
      if (request.origin) {
        throw std::invalid_argument("--origin: " + request.cloud + " is georeferenced (CRS " +
                                    (request.crs ? "--crs " + crs : crs.substr(0, 60) + " from its " + cloud.crs.source) +
                                    "): the CRS places it on the earth; drop --origin");
      }
      if (request.crs && !cloud.crs.empty() && *request.crs != cloud.crs.definition)
        spdlog::warn("plan: --crs {} overrides the CRS of {} ({})", *request.crs, request.cloud, cloud.crs.source);
      // The frame's origin: the middle of the cloud, at height 0 of its datum (heights stay heights).
      const Eigen::Vector3d centre = cloud.file_box.center();
      frame_.file_origin = {std::round(centre.x()), std::round(centre.y()), 0.0};
      georeference_.emplace(crs, frame_.file_origin, cloud.crs.vertical_unit_m);
      georeference_->toLocal(cloud.points, cloud.shift);
      frame_.crs = georeference_->crsName();
      frame_.crs_source = request.crs ? "--crs" : cloud.crs.source;
      frame_.transformation = georeference_->transformation();
      frame_.accuracy_m = georeference_->accuracyM();
      frame_.vertical_datum = georeference_->verticalDatum()->name();
      frame_.origin = georeference_->frame().origin();
      earth_ = georeference_->frame();
      vertical_ = georeference_->verticalDatum();
      spdlog::info("plan: {} in CRS {} ({}); local ENU origin at {:.8f} N, {:.8f} E (file {:.3f}, {:.3f}) via {}",
                   request.cloud, frame_.crs, frame_.crs_source, frame_.origin->lat, frame_.origin->lon,
                   frame_.file_origin.x(), frame_.file_origin.y(), frame_.transformation);
    } else if (request.origin) {
      // --origin places the file's (0, 0, 0); the local origin lies at the shift from it.
      earth_ = LocalFrame(LocalFrame(*request.origin).toGeodetic(shift_));
      frame_.origin = earth_->origin();
      frame_.vertical_datum = "the --origin altitude's (taken as above mean sea level)";
    }
    frame_.mapping = frameMapping(frame_, georeference_.has_value());
    points_ = std::move(cloud.points);
  }

  /// File coordinates (the CRS's where there is one) → local ENU.
  Eigen::Vector3d toLocal(const Eigen::Vector3d& file) const {
    return georeference_ ? georeference_->toLocal(file) : Eigen::Vector3d(file - shift_);
  }
  Eigen::AlignedBox3d toLocal(const Eigen::AlignedBox3d& file) const {
    return georeference_ ? georeference_->toLocal(file) : Eigen::AlignedBox3d(file.min() - shift_, file.max() - shift_);
  }

  std::vector<Eigen::Vector3f>& points() { return points_; }
  const CloudFrame& frame() const { return frame_; }
  /// The earth frame of the exports: the origin's, or 0, 0, 0 for the altitude checks.
  LocalFrame earth() const { return earth_.value_or(LocalFrame(GeodeticOrigin{})); }
  std::shared_ptr<const VerticalDatum> vertical() const { return vertical_; }

 private:
  Eigen::Vector3d shift_ = Eigen::Vector3d::Zero();
  std::optional<Georeference> georeference_;
  std::vector<Eigen::Vector3f> points_;
  CloudFrame frame_;
  std::optional<LocalFrame> earth_;
  std::shared_ptr<const VerticalDatum> vertical_;
};

/// The cloud's points in the box; the box given (in the request's frame), or derived.
std::vector<Eigen::Vector3f> boxedCloud(const PlanRequest& request, LocalCloud& cloud, Eigen::AlignedBox3d& box) {
  std::vector<Eigen::Vector3f>& points = cloud.points();
  if (!request.box) {
    box = derivedBox(points, request.box_margin_m, request.ceiling_m);
    return std::move(points);
  }
  requireSolidBox(*request.box);
  box = request.input_frame == InputFrame::File ? cloud.toLocal(*request.box) : *request.box;
  const std::size_t all = points.size();
  std::vector<Eigen::Vector3f> inside;
  for (const Eigen::Vector3f& p : points)
    if (box.contains(p.cast<double>())) inside.push_back(p);
  if (inside.empty()) {
    throw std::runtime_error(request.cloud + ": none of its " + std::to_string(all) + " points lies in the box " +
                             describe(*request.box) +
                             (request.input_frame == InputFrame::File ? " (file coordinates; local " + describe(box) + ")"
                                                                      : " (local frame)"));
  }
  if (inside.size() < all) spdlog::info("plan: kept {} of {} points inside the box", inside.size(), all);
  return inside;
}

/// The start above a landing site: take-off altitude over it, under the ceiling.
Eigen::Vector3d startAbove(const Eigen::Vector3d& landing, const Eigen::AlignedBox3d& box, const config::MissionConfig& config) {
  const double top = box.max().z() - config.vehicle.inflatedHalfExtents().z() - 0.1;
  return {landing.x(), landing.y(), std::min(landing.z() + config.mission.takeoff_altitude_m, top)};
}

/// The start (given, above the landing site, or the default), checked against the box and the
/// map, and home under it.
void placeStartAndHome(const std::optional<Eigen::Vector3d>& start, const std::optional<Eigen::Vector3d>& landing,
                       const config::MissionConfig& config, const mapping::CollisionModel& model,
                       const std::vector<Eigen::Vector3f>& points, PlannedFlight& out) {
  out.start = landing ? startAbove(*landing, out.box, config) : start ? *start : defaultStart(points, out.box, config);
  const std::string name = landing ? "the start above --landing " + describe(*landing)
                           : start ? "the start"
                                   : "the default start (pass --start)";
  if (!out.box.contains(out.start)) {
    throw std::invalid_argument(name + " " + describe(out.start) + " is outside the box " + describe(out.box));
  }
  if (!model.isFree(out.start)) {
    // The nearest free position within reach (world.home_search_radius_m, as a mission's home is
    // moved), sideways or up: below, unknown space under a surface seen from above counts as free.
    const double radius = config.world.home_search_radius_m;
    const auto free = [&](const Eigen::Vector3d& p) {
      return p.z() >= out.start.z() && out.box.contains(p) && model.isFree(p);
    };
    const std::vector<Eigen::Vector3d> offsets =
        radius > 0.0 ? planning::latticeOffsets(radius, model.resolution()) : std::vector<Eigen::Vector3d>{};
    const auto o = std::find_if(offsets.begin(), offsets.end(), [&](const Eigen::Vector3d& d) { return free(out.start + d); });
    if (o == offsets.end()) {
      throw std::invalid_argument(name + " " + describe(out.start) +
                                  " is in an obstacle: the vehicle (with its safety margin) touches the cloud there, "
                                  "and no free position lies within world.home_search_radius_m " +
                                  formatNumber(radius) + " m of it");
    }
    spdlog::warn("plan: {} {} is in an obstacle (the vehicle with its safety margin touches the cloud); moved {:.2f} m "
                 "to the nearest free position {}",
                 name, describe(out.start), o->norm(), describe(out.start + *o));
    out.start += *o;
  }
  const double footprint = config.vehicle.inflatedHalfExtents().head<2>().maxCoeff();
  const double ground = highestPointNear(points, out.start.head<2>(), footprint, out.start.z())
                            .value_or(std::min(lowestPoint(points), out.start.z()));
  out.home = {out.start.x(), out.start.y(), ground};
}

/// Pours the particles over the cloud's colliders from the start; returns the NBVs worth a
/// flight (gain >= mission.min_gain_threshold), the others go to `out.dropped`.
std::vector<nbv::Viewpoint> findNbvs(const PlanRequest& request, const config::MissionConfig& config, PlannedFlight& out,
                                     StageClock& clock) {
  out.colliders = mapping::colliderCloud(out.cloud, config.map, config.particle.simulation.cpu_threads);
  auto generator = nbv::NbvGenerator::create(config.particle.backend, config.particle.simulation,
                                             nbv::Box{out.box.min().cast<float>(), out.box.max().cast<float>()});
  generator->addColliders(out.colliders);
  spdlog::info("plan: {} collider points ({} kept by the particles' simulation)", out.colliders.size(),
               generator->colliderCount());
  clock.done("colliders");
  report::ProgressBar bar("plan: particles", 0.0, stderr, report::ProgressBar::modeFor(stderr, true));
  generator->setTileProgress([&](std::size_t done, std::size_t total) {
    bar.setTotal(double(total));
    bar.update(double(done), "tiles");
  });
  out.nbvs = generator->run(out.start.cast<float>());
  bar.finish("tiles");
  clock.done("particles");
  out.gain_cells = generator->gainCells();
  out.gain_cell_size = config.particle.simulation.gain_cell_horizontal;
  spdlog::info("plan: {} NBVs after {} steps on {} ({:.0f} ms)", out.nbvs.viewpoints.size(), out.nbvs.steps,
               out.nbvs.backend, out.nbvs.compute_ms);

  const double threshold = config.mission.min_gain_threshold;
  std::vector<nbv::Viewpoint> worth;
  for (const nbv::Viewpoint& v : out.nbvs.viewpoints) {
    if (v.gain >= threshold) {
      worth.push_back(v);
    } else {
      out.dropped.push_back({v.rank, v.gain, "gain " + formatNumber(v.gain) + " below mission.min_gain_threshold " +
                                                 formatNumber(threshold)});
    }
  }
  if (worth.empty()) {
    const double best = out.nbvs.viewpoints.empty() ? 0.0 : out.nbvs.viewpoints.front().gain;
    throw std::runtime_error(request.cloud + ": no gap worth a flight: the best NBV gains " + formatNumber(best) +
                             " particles, below mission.min_gain_threshold " + formatNumber(threshold));
  }
  return worth;
}

/// The NBVs worth flying split over mission.batteries sorties (sorties.hpp); `out.route` gets
/// them one after another, `out.dropped` what planning and the batteries left out.
void planSortiesOf(const mapping::CollisionModel& model, const std::vector<nbv::Viewpoint>& worth,
                   const config::MissionConfig& config, PlannedFlight& out) {
  std::vector<planning::DroppedNbv> dropped;
  const SplitLimits limits{out.budget_s, config.mission.batteries, config.mission.battery_swap_s};
  for (SortieRoute& s : planSorties(model, out.start, worth, config, limits, dropped)) {
    PlannedSortie sortie;
    sortie.route = std::move(s.plan);
    out.sorties.push_back(std::move(sortie));
  }
  for (const planning::DroppedNbv& d : dropped) {
    const auto v = std::find_if(worth.begin(), worth.end(), [&](const nbv::Viewpoint& x) { return x.rank == d.rank; });
    out.dropped.push_back({d.rank, v == worth.end() ? 0.0 : v->gain, d.reason});
  }
  // One after another, for route.json and the report: each sortie's times follow the last's.
  out.route.route = planning::startRoute(out.start, 0.0);
  for (const PlannedSortie& sortie : out.sorties) {
    const double t0 = out.route.route.flight_time_s;
    for (std::size_t i = 1; i < sortie.route.route.waypoints.size(); ++i) {
      planning::Waypoint w = sortie.route.route.waypoints[i];
      w.t += t0;
      out.route.route.waypoints.push_back(w);
    }
    out.route.route.flight_time_s += sortie.route.route.flight_time_s;
    out.route.route.length_m += sortie.route.route.length_m;
    out.route.order.insert(out.route.order.end(), sortie.route.order.begin(), sortie.route.order.end());
  }
  out.route.ordered = static_cast<int>(out.route.order.size());
}

/// plan_summary.json's stage_s: {"load": s, ...}.
nlohmann::json stageSeconds(const std::vector<std::pair<std::string, double>>& stages) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [stage, s] : stages) out[stage] = std::round(s * 1000.0) / 1000.0;
  return out;
}

/// The process's peak resident memory, bytes.
std::size_t peakResidentBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return std::size_t(usage.ru_maxrss) * 1024;  // kB on Linux
}

/// The exports' file stem of sortie k: mission-1, mission-2, ...; mission when there is one.
std::string exportStem(const PlannedFlight& f, std::size_t k) {
  return f.sorties.size() > 1 ? "mission-" + std::to_string(k + 1) : "mission";
}

/// The routes the vehicle flies: the sorties', or the one route.
std::vector<const planning::RoutePlan*> flownRoutes(const PlannedFlight& out) {
  if (out.sorties.empty()) return {&out.route};
  std::vector<const planning::RoutePlan*> routes;
  for (const PlannedSortie& s : out.sorties) routes.push_back(&s.route);
  return routes;
}
}  // namespace

std::vector<double> parseNumberList(std::string_view text, std::size_t count, const char* what) {
  std::vector<double> values;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = text.find(',', begin);
    std::string_view field = text.substr(begin, comma == std::string_view::npos ? std::string_view::npos : comma - begin);
    while (!field.empty() && field.front() == ' ') field.remove_prefix(1);
    while (!field.empty() && field.back() == ' ') field.remove_suffix(1);
    double v = 0.0;
    if (!file_formats::parseNumber(field, v) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string(what) + " \"" + std::string(text) + "\": \"" +
                                  std::string(field) + "\" is not a finite number");
    }
    values.push_back(v);
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
  if (values.size() != count) {
    throw std::invalid_argument(std::string(what) + " \"" + std::string(text) + "\": expected " +
                                std::to_string(count) + " comma-separated numbers, got " +
                                std::to_string(values.size()));
  }
  return values;
}

Eigen::AlignedBox3d parseBox(std::string_view text) {
  const std::vector<double> v = parseNumberList(text, 6, "--bbox xmin,ymin,zmin,xmax,ymax,zmax");
  const Eigen::AlignedBox3d box(Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5]));
  requireSolidBox(box);
  return box;
}

Eigen::Vector3d parsePosition(std::string_view text, const char* what) {
  const std::vector<double> v = parseNumberList(text, 3, what);
  return {v[0], v[1], v[2]};
}

InputFrame parseInputFrame(std::string_view text) {
  if (text == "file") return InputFrame::File;
  if (text == "local") return InputFrame::Local;
  throw std::invalid_argument("--bbox-crs \"" + std::string(text) + "\": expected file or local");
}

nlohmann::json cloudFrameJson(const CloudFrame& f) {
  nlohmann::json origin = nullptr;
  if (f.origin) origin = {{"lat", f.origin->lat}, {"lon", f.origin->lon}, {"alt", f.origin->alt}};
  return {{"file_origin", vec(f.file_origin)},
          {"crs", f.crs.empty() ? nlohmann::json(nullptr) : nlohmann::json(f.crs)},
          {"crs_source", f.crs_source},
          {"transformation", f.transformation},
          {"accuracy_m", f.accuracy_m},
          {"vertical_datum", f.vertical_datum},
          {"origin", origin},
          {"mapping", f.mapping}};
}

PlannedFlight planFlight(const PlanRequest& request) {
  config::MissionConfig config = config::withRunSeed(request.config);
  // A recorded cloud's NBVs depend on the cloud alone: steps from the box, not the clock; and
  // where the cloud ends is no gap.
  nbv::SimulationParams& simulation = config.particle.simulation;
  if (simulation.fall_steps_factor == 0.f) simulation.fall_steps_factor = nbv::kPlanFallStepsFactor;
  simulation.count_open_edges = false;
  PlannedFlight out;
  StageClock clock(out);
  requireMemoryForCloud(request.cloud);
  LocalCloud cloud(request);
  out.frame = cloud.frame();
  out.cloud = boxedCloud(request, cloud, out.box);
  out.cloud_points = out.cloud.size();
  spdlog::info("plan: {} points of {} in the box {}", out.cloud.size(), request.cloud, describe(out.box));
  clock.done("load");
  // Before the map and the colliders (minutes at survey scale): the particles' plan fits.
  nbv::requireFeasibleRun(simulation, nbv::Box{out.box.min().cast<float>(), out.box.max().cast<float>()},
                          config.particle.backend);
  config.planning.box_min = config.map.box_min = out.box.min();
  config.planning.box_max = config.map.box_max = out.box.max();

  // The map: occupied cells only (see unknownPolicyNote).
  out.map = std::make_shared<mapping::OccupancyMap>(config.map);
  const mapping::OccupancyMap& map = *out.map;
  out.map->insertOccupiedOnly(out.cloud);
  clock.done("map");
  const mapping::CollisionModel model(map, config.vehicle, mapping::UnknownPolicy::Optimistic);
  spdlog::info("plan: unknown space {}", unknownPolicyNote(config.vehicle));
  clock.done("collision model");
  const std::optional<Eigen::Vector3d> start =
      request.start && request.input_frame == InputFrame::File ? cloud.toLocal(*request.start) : request.start;
  const std::optional<Eigen::Vector3d> landing =
      request.landing && request.input_frame == InputFrame::File ? cloud.toLocal(*request.landing) : request.landing;
  placeStartAndHome(start, landing, config, model, out.cloud, out);

  // The budget the route may use: take-off climbs straight to the start, landing descends.
  const planning::FlightLimits& limits = config.planning.limits;
  out.takeoff_s = verticalTime(out.start, out.home, limits);
  out.landing_s = out.takeoff_s;
  out.budget_s = config.mission.flight_time_budget_s - config.mission.reserve_s - out.takeoff_s - out.landing_s;
  if (!(out.budget_s > 0.0)) {
    throw std::invalid_argument("mission.flight_time_budget_s " + formatNumber(config.mission.flight_time_budget_s) +
                                " s is too short to reach any NBV: reserve, take-off and landing take it all");
  }

  // The route, under the budget, back to the start (with several batteries, the sorties);
  // checked once more against the map.
  const std::vector<nbv::Viewpoint> worth = findNbvs(request, config, out, clock);
  if (config.mission.batteries > 1) {
    planSortiesOf(model, worth, config, out);
  } else {
    out.route = routeUnderBudget(model, out.start, worth, config, out.budget_s, out.dropped);
  }
  clock.done("route");
  const planning::RouteValidator validator(model, config.planning.motionResolution(map.resolution()));
  const std::vector<const planning::RoutePlan*> flown = flownRoutes(out);
  for (std::size_t k = 0; k < flown.size(); ++k) {
    if (const auto blocked = validator.firstBlocked(flown[k]->route)) {
      throw std::runtime_error("the planned route" + (out.sorties.empty() ? std::string() : " of sortie " + std::to_string(k + 1)) +
                               " collides with the map at segment " + std::to_string(blocked->segment));
    }
  }
  out.route.dropped.clear();
  for (const DroppedView& d : out.dropped) out.route.dropped.push_back({d.rank, d.reason});

  // Geofence and altitude limits (the frame only matters for heights over the ellipsoid).
  const auto flightPlanOf = [&](const planning::Route& route) {
    FlightPlan f{route, out.box, out.home, cloud.earth(), limits, cloud.vertical(), frameNote(out.frame), {}};
    for (const nbv::Viewpoint& v : out.nbvs.viewpoints) f.gaps[v.rank] = v.gap.cast<double>();
    return f;
  };
  const auto flightTimeOf = [&](const planning::Route& route) {
    return out.takeoff_s + route.flight_time_s + holdsTime(route, config.flight_export.nbv_hold_s) + out.landing_s;
  };
  out.flight = flightPlanOf(flown.front()->route);
  // Absolute altitudes need the heights' datum placed: say so now, before any output.
  if (out.placed() && out.flight->heights && config.flight_export.altitude_frame == config::AltitudeFrame::Absolute)
    out.flight->heights->egm96Height(out.flight->frame.toGeodetic(out.home));
  if (out.sorties.empty()) {
    out.flight_time_s = flightTimeOf(out.route.route);
    out.violations = checkFlightPlan(*out.flight, config.flight_export, out.budget_s);
    requireFlyable(*out.flight, config.flight_export, out.budget_s);
    clock.done("checks");
    return out;
  }
  for (std::size_t k = 0; k < out.sorties.size(); ++k) {
    PlannedSortie& sortie = out.sorties[k];
    sortie.flight = flightPlanOf(sortie.route.route);
    sortie.flight_time_s = flightTimeOf(sortie.route.route);
    out.flight_time_s += sortie.flight_time_s;
    sortie.violations = checkFlightPlan(*sortie.flight, config.flight_export, out.budget_s);
    for (Violation v : sortie.violations) {
      v.message = "sortie " + std::to_string(k + 1) + ": " + v.message;
      out.violations.push_back(v);
    }
    requireFlyable(*sortie.flight, config.flight_export, out.budget_s);
  }
  clock.done("checks");
  return out;
}

nlohmann::json nbvsJson(const nbv::NbvResult& result) {
  return {{"backend", result.backend},
          {"steps", result.steps},
          {"converged", result.converged},
          {"compute_ms", result.compute_ms},
          {"colliders", result.colliders},
          {"nbvs", planning::viewpointsJson(result.viewpoints)}};
}

nlohmann::json planSummaryJson(const PlannedFlight& f, const PlanRequest& request) {
  const config::MissionConfig& c = request.config;
  nlohmann::json dropped = nlohmann::json::array();
  for (const DroppedView& d : f.dropped) dropped.push_back({{"rank", d.rank}, {"gain", d.gain}, {"reason", d.reason}});
  nlohmann::json violations = nlohmann::json::array();
  for (const Violation& v : f.violations) violations.push_back(v.message);
  const nlohmann::json frame = cloudFrameJson(f.frame);
  nlohmann::json exports = nlohmann::json::array({"nbvs.json", "route.json", "plan_summary.json", "map.bt", "report.html"});
  nlohmann::json sorties = nlohmann::json::array();
  for (std::size_t k = 0; k < f.sorties.size(); ++k) {
    const PlannedSortie& s = f.sorties[k];
    nlohmann::json files = nlohmann::json::array();
    if (f.placed())
      for (const std::string& name : flightExportFiles(exportStem(f, k))) files.push_back(name), exports.push_back(name);
    sorties.push_back({{"sortie", k + 1},
                       {"nbvs_flown", s.route.order},
                       {"flight_time_s", s.flight_time_s},
                       {"route_time_s", s.route.route.flight_time_s},
                       {"length_m", s.route.route.length_m},
                       {"files", files}});
  }
  if (f.placed() && f.sorties.empty()) {
    for (const char* name : kFlightExportFiles) exports.push_back(name);
  }
  const double swaps = f.sorties.empty() ? 0.0 : double(f.sorties.size() - 1) * c.mission.battery_swap_s;
  return {{"cloud", request.cloud},
          {"cloud_points", f.cloud_points},
          {"box", {{"min", vec(f.box.min())}, {"max", vec(f.box.max())}, {"derived", !request.box.has_value()}}},
          {"start", vec(f.start)},
          {"home", vec(f.home)},
          {"origin", frame["origin"]},
          {"frame", frame},
          {"unknown_space", unknownPolicyNote(c.vehicle)},
          {"backend", f.nbvs.backend},
          {"steps", f.nbvs.steps},
          {"nbvs_found", f.nbvs.viewpoints.size()},
          {"nbvs_flown", f.route.order},
          {"dropped", dropped},
          {"flight_time_s", f.flight_time_s},
          {"route_time_s", f.route.route.flight_time_s},
          {"takeoff_s", f.takeoff_s},
          {"landing_s", f.landing_s},
          {"length_m", f.route.route.length_m},
          {"budget", {{"flight_time_budget_s", c.mission.flight_time_budget_s},
                      {"reserve_s", c.mission.reserve_s},
                      {"route_budget_s", f.budget_s},
                      {"batteries", c.mission.batteries},
                      {"battery_swap_s", c.mission.battery_swap_s}}},
          {"sorties", sorties},
          {"stage_s", stageSeconds(f.stage_s)},
          {"stage_cpu_s", stageSeconds(f.stage_cpu_s)},
          {"peak_rss_bytes", peakResidentBytes()},
          {"total_time_s", f.flight_time_s + swaps},
          {"violations", violations},
          {"files", exports},
          {"geodetic_exports", f.placed() ? "written" : "not written: the cloud names no CRS and no --origin was given "
                                                         "(its frame is not placed on the earth)"}};
}

void writePlanOutputs(const std::filesystem::path& dir, const PlannedFlight& flight, const PlanRequest& request) {
  std::filesystem::create_directories(dir);
  const nlohmann::json frame = cloudFrameJson(flight.frame);
  nlohmann::json nbvs = nbvsJson(flight.nbvs);
  nbvs["frame"] = frame;
  file_formats::writeFileAtomically(dir / "nbvs.json", nbvs.dump(2) + "\n");
  nlohmann::json route = nlohmann::json::parse(planning::routeToJson(flight.route, request.config.vehicle));
  route["frame"] = frame;
  if (!flight.sorties.empty()) {
    route["sorties"] = nlohmann::json::array();
    for (const PlannedSortie& s : flight.sorties) {
      nlohmann::json one = nlohmann::json::parse(planning::routeToJson(s.route, request.config.vehicle));
      route["sorties"].push_back({{"waypoints", one["waypoints"]}, {"flight_time_s", s.flight_time_s},
                                  {"length_m", one["length_m"]}, {"nbvs", s.route.order}});
    }
  }
  file_formats::writeFileAtomically(dir / "route.json", route.dump(2) + "\n");
  const nlohmann::json summary = planSummaryJson(flight, request);
  file_formats::writeFileAtomically(dir / "plan_summary.json", summary.dump(2) + "\n");
  flight.map->save((dir / "map.bt").string());
  if (flight.placed() && flight.sorties.empty()) {
    writeFlightExports(dir, flight.flight.value(), request.config.flight_export);
  } else if (flight.placed()) {
    for (std::size_t k = 0; k < flight.sorties.size(); ++k)
      writeFlightExports(dir, *flight.sorties[k].flight, request.config.flight_export, exportStem(flight, k));
  } else {
    spdlog::warn("plan: the cloud names no CRS and no --origin was given: nbvs.json, route.json and the report "
                 "are written, the flight-controller missions (mission.plan, .waypoints, .kml, .geojson, .kmz) are not");
  }

  report::ReportData report;
  report.title = "plan · " + std::filesystem::path(request.cloud).filename().string();
  report.run = summary;
  const report::ReportOptions page;
  report.cloud = report::evenSampleOf(flight.cloud, page.maxCloudPoints);
  report.colliders = report::evenSampleOf(flight.colliders, page.maxColliders);
  report.cloudPoints = flight.cloud.size();
  report.colliderPoints = flight.colliders.size();
  report.gainCellSize = flight.gain_cell_size;
  for (const nbv::GainCell& g : flight.gain_cells) report.gain.push_back({g.centre, static_cast<float>(g.count)});
  report.nbvs = nbvs["nbvs"];
  report.route = route;
  report::writeReport(dir, report);
}

}  // namespace flight_plan
