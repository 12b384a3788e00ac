// Zhou et al.'s FUEL (RA-L 2021; HKUST-Aerial-Robotics/FUEL, fast_exploration_manager.cpp and
// frontier_finder.cpp) as a strategy in our loop: the frontier information structure kept
// across map updates, viewpoints per cluster, a global tour over the clusters' best viewpoints
// as an open ATSP, the local refinement of the next clusters' viewpoints, the route to the
// next viewpoint (cut at max_goal_distance_m), and replanning while it is flown.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "mission/fuel.hpp"
#include "mission/strategies.hpp"
#include "planning/tour_order.hpp"
#include "planning/trajectory.hpp"
#include "stopwatch.hpp"

namespace mission {

namespace {

/// `path` up to `length` metres along it (the whole path when shorter).
planning::Path truncated(const planning::Path& path, double length) {
  planning::Path out{path.front()};
  double left = length;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double step = (path[i] - path[i - 1]).norm();
    if (step >= left) {
      if (left > 1e-6) out.push_back(path[i - 1] + (path[i] - path[i - 1]) * (left / step));
      return out;
    }
    left -= step;
    out.push_back(path[i]);
  }
  return out;
}

nbv::Viewpoint reportViewpoint(const FuelViewpoint& v, const mapping::TrackedFrontier& cluster, int rank) {
  nbv::Viewpoint out;
  out.rank = rank;
  out.gain = float(v.visible);
  out.normalized_gain = 1.0f;
  out.gap = cluster.centroid.cast<float>();
  out.view_position = v.position.cast<float>();
  out.yaw = float(v.yaw);
  return out;
}

class FuelStrategy : public ExplorationStrategy {
 public:
  FuelStrategy(const config::FuelStrategyParams& params, planning::PlanningParams planning, SensorView view)
      : params_(params.scale_with_sensor_range ? params.scaled(view.rangeM() / params.reference_range_m) : params),
        planning_(std::move(planning)),
        view_(view) {}

  std::string name() const override { return "fuel"; }
  bool readsFrontiers() const override { return true; }
  double viewSweepDeg() const override { return view_.sweepDeg(); }
  bool sweepsOnArrival() const override { return true; }
  void forgetLatestPlan() override { flown_ = flown_before_; }

  StrategyPlan plan(MapState& state, const VehicleState& vehicle) override {
    StrategyPlan out;
    flown_before_ = flown_;
    Stopwatch watch;
    updateClusters(state);
    out.compute_ms["frontiers"] = watch.lap();
    const planning::PathPlanner planner(state.collision, planning_);
    sampleNewViewpoints(state, planner);
    out.compute_ms["viewpoints"] = watch.lap();
    std::vector<const mapping::TrackedFrontier*> active;
    for (const mapping::TrackedFrontier& c : fis_->clusters())
      if (!views_.at(c.id).empty() && !unreachable_.count(c.id)) active.push_back(&c);
    if (active.empty()) {
      out.note = fis_->clusters().empty() ? "no frontier cluster left"
                 : unreachable_.empty()
                     ? "no viewpoint sees more than " + std::to_string(params_.min_visible_cells) + " cells of any of the " +
                           std::to_string(fis_->clusters().size()) + " frontier clusters"
                     : "of the " + std::to_string(fis_->clusters().size()) + " frontier clusters, " +
                           std::to_string(unreachable_.size()) + " have viewpoints no path reaches, the others none";
      return out;
    }
    // Flying through, the vehicle's own heading of motion; stopping at every waypoint, the way
    // it arrived, as FUEL's vehicle would fly on.
    const Eigen::Vector3d motion = planning_.limits.fly_through ? Eigen::Vector3d(vehicle.velocity.normalized())
                                                                : arrivalMotion(vehicle.position);
    FreeSpaceLengths& grid = freeSpace(state);
    const Tour tour = globalTour(active, vehicle, motion, grid, out.compute_ms);
    watch.lap();  // globalTour timed its own stages
    const std::vector<Choice> choices = nextViewpoints(active, tour, vehicle, motion, grid);
    out.compute_ms["refine"] = watch.lap();
    for (const Choice& choice : choices) {
      // A viewpoint sampled in an earlier round may have been closed by what was seen since.
      std::optional<planning::Path> path;
      if (planner.isValid(choice.view.position)) path = planner.plan(vehicle.position, choice.view.position);
      if (!path) {
        // Left out until the map changes it (FUEL would try it again every round).
        unreachable_.insert(choice.cluster->id);
        continue;
      }
      out.route = planning::startRoute(vehicle.position, vehicle.yaw);
      planning::appendLeg(out.route, truncated(*path, params_.max_goal_distance_m), choice.view.yaw, 1, planning_.limits);
      out.best_gain = choice.view.visible;
      out.goal = "viewpoint";
      out.note = "viewpoint of cluster " + std::to_string(choice.cluster->id) + " seeing " +
                 std::to_string(choice.view.visible) + " cells; tour of " + std::to_string(active.size()) + " clusters (" +
                 std::to_string(fis_->clusters().size() - active.size()) + " without viewpoints)";
      break;
    }
    out.compute_ms["path"] = watch.lap();
    for (std::size_t k = 0; k < tour.order.size(); ++k) {
      const mapping::TrackedFrontier& c = *active[std::size_t(tour.order[k] - 1)];
      out.viewpoints.push_back(reportViewpoint(views_.at(c.id).front(), c, int(k) + 1));
    }
    if (out.empty()) {
      out.note = "no path to the viewpoints of the next " + std::to_string(choices.size()) + " clusters of the tour";
      return out;
    }
    flown_ = {out.route, fis_->revision()};
    return out;
  }

  bool replanDue(MapState& state, const VehicleState&, double flown_s) override {
    if (flown_s >= params_.replan_interval_s) return true;
    if (flown_s < params_.replan_min_time_s || !fis_) return false;
    // FUEL's isFrontierCovered: a cluster the map changed in has lost enough of its cells.
    const std::optional<Eigen::AlignedBox3d> region = mapping::changedRegion(state.map, flown_.revision);
    if (!region) return true;
    if (region->isEmpty()) return false;
    for (const mapping::TrackedFrontier& c : fis_->clusters()) {
      if (!c.bounds.intersects(*region)) continue;
      const auto lost = std::count_if(c.cells.begin(), c.cells.end(),
                                      [&](const Eigen::Vector3d& p) { return !state.frontiers.isFrontier(p); });
      if (double(lost) >= params_.min_view_finish_fraction * double(c.cells.size())) return true;
    }
    return false;
  }

 private:
  /// The open ATSP over the vehicle (node 0) and the active clusters' best viewpoints.
  struct Tour {
    std::vector<int> order;              ///< nodes 1..n in visiting order
    std::vector<double> vehicle_length;  ///< per node, the path length from the vehicle, m
  };
  /// A viewpoint to fly to and the cluster it sees.
  struct Choice {
    FuelViewpoint view;
    const mapping::TrackedFrontier* cluster;
  };
  /// What the strategy remembers of the route it planned last.
  struct Flown {
    planning::Route route;
    std::uint64_t revision = 0;  ///< of the map it was planned on
  };
  /// The free-space grid, its nodes judged again where the map changed since the last round.
  FreeSpaceLengths& freeSpace(MapState& state) {
    const std::optional<Eigen::AlignedBox3d> region = grid_ ? mapping::changedRegion(state.map, grid_revision_) : std::nullopt;
    if (region) {
      grid_->forget(*region);
    } else {
      const mapping::VehicleShape& shape = state.collision.shape();
      grid_.emplace(state.frontiers, state.box.intersection(state.frontiers.bounds()), params_.cost_grid_step_m,
                    shape.boundingRadius() + shape.safety_margin, state.map.resolution());
    }
    grid_revision_ = state.map.revision();
    return *grid_;
  }

  void updateClusters(MapState& state) {
    if (!fis_) {
      mapping::FrontierStructureParams p;
      const double cell_area = state.map.resolution() * state.map.resolution();
      p.min_cluster_cells = std::size_t(std::max(0.0, std::floor(params_.cluster_min_area_m2 / cell_area + 1e-9)));
      p.max_cluster_radius_xy_m = params_.cluster_size_xy_m;
      p.downsample_voxel_m = params_.downsample_voxel_m;
      p.min_height_m = params_.min_frontier_height_m;
      fis_.emplace(p);
    }
    const mapping::FrontierStructure::Changes changes = fis_->update(state.map, state.frontiers);
    for (const std::uint64_t id : changes.removed) {
      views_.erase(id);
      sampled_.erase(id);
      unreachable_.erase(id);
      for (auto it = pairs_.begin(); it != pairs_.end();)
        it = it->first.first == id || it->first.second == id ? pairs_.erase(it) : std::next(it);
    }
  }

  void sampleNewViewpoints(MapState& state, const planning::PathPlanner& planner) {
    for (const mapping::TrackedFrontier& c : fis_->clusters()) {
      auto& views = views_[c.id];
      if (sampled_.insert(c.id).second) views = sampleViewpoints(c, params_, view_, planner, state.frontiers);
    }
  }

  /// The path lengths from `from` to each of `to`: the straight line where the vehicle may fly
  /// it, else through the free-space grid (all those from one search), else FUEL's blocked length.
  std::vector<double> lengths(const Eigen::Vector3d& from, const std::vector<Eigen::Vector3d>& to,
                              FreeSpaceLengths& grid) const {
    std::vector<double> out(to.size());
    std::vector<std::size_t> blocked;
    for (std::size_t k = 0; k < to.size(); ++k) {
      out[k] = (to[k] - from).norm();
      if (!grid.straight(from, to[k])) blocked.push_back(k);
    }
    if (blocked.empty()) return out;
    std::vector<Eigen::Vector3d> targets;
    for (const std::size_t k : blocked) targets.push_back(to[k]);
    const std::vector<double> through = grid.lengthsFrom(from, targets);
    for (std::size_t b = 0; b < blocked.size(); ++b)
      out[blocked[b]] = std::isfinite(through[b]) ? through[b] : params_.blocked_length_m;
    return out;
  }

  /// The tour, with the wall time of its costs and of its order in `compute_ms`.
  Tour globalTour(const std::vector<const mapping::TrackedFrontier*>& active, const VehicleState& vehicle,
                  const Eigen::Vector3d& motion, FreeSpaceLengths& grid, std::map<std::string, double>& compute_ms) {
    Stopwatch watch;
    const std::size_t n = active.size();
    std::vector<Eigen::Vector3d> points{vehicle.position};
    std::vector<double> yaws{vehicle.yaw};
    for (const auto* c : active) {
      points.push_back(views_.at(c->id).front().position);
      yaws.push_back(views_.at(c->id).front().yaw);
    }
    const std::vector<Eigen::Vector3d> bests(points.begin() + 1, points.end());
    Tour tour;
    tour.vehicle_length = lengths(vehicle.position, bests, grid);
    tour.vehicle_length.insert(tour.vehicle_length.begin(), 0.0);
    // The lengths between clusters are kept while both are (FUEL's costs_ of each frontier):
    // a cluster new to the tour is costed to the others in one search, newest first (the
    // structure appends new clusters), so that an older one has none left to search for.
    for (std::size_t i = n; i-- > 0;) {
      std::vector<std::size_t> missing;
      for (std::size_t j = 0; j < n; ++j)
        if (j != i && !pairs_.count(std::minmax(active[i]->id, active[j]->id))) missing.push_back(j);
      if (missing.empty()) continue;
      std::vector<Eigen::Vector3d> to;
      for (const std::size_t j : missing) to.push_back(bests[j]);
      const std::vector<double> found = lengths(bests[i], to, grid);
      for (std::size_t m = 0; m < missing.size(); ++m) pairs_[std::minmax(active[i]->id, active[missing[m]]->id)] = found[m];
    }
    const Eigen::MatrixXd cost = fuelTourCosts(
        points, yaws, motion,
        [&](int i, int j) {
          return i == 0 ? tour.vehicle_length[std::size_t(j)]
                        : pairs_.at(std::minmax(active[std::size_t(i - 1)]->id, active[std::size_t(j - 1)]->id));
        },
        planning_.limits, params_.w_dir);
    compute_ms["costs"] = watch.lap();
    tour.order = n == 1 ? std::vector<int>{1}
                        : planning::orderTour(cost, planning_.exact_order_max, planning_.order_restarts, planning_.seed);
    compute_ms["tour"] = watch.lap();
    return tour;
  }

  /// FUEL's getTopViewpointsInfo for one cluster: its best viewpoint min_candidate_dist_m or
  /// more from the vehicle, else its best.
  const FuelViewpoint& topViewpoint(const mapping::TrackedFrontier& c, const Eigen::Vector3d& vehicle) const {
    const std::vector<FuelViewpoint>& views = views_.at(c.id);
    for (const FuelViewpoint& v : views)
      if ((v.position - vehicle).norm() >= params_.min_candidate_dist_m) return v;
    return views.front();
  }

  /// FUEL's getViewpointsInfo: up to top_view_num viewpoints seeing more than max_decay of the
  /// best one's cells, min_candidate_dist_m from the vehicle (where none is, regardless).
  std::vector<FuelViewpoint> refinementGroup(const mapping::TrackedFrontier& c, const Eigen::Vector3d& vehicle) const {
    const std::vector<FuelViewpoint>& views = views_.at(c.id);
    const double threshold = std::floor(views.front().visible * params_.max_decay);
    for (const bool keep_distance : {true, false}) {
      std::vector<FuelViewpoint> group;
      for (const FuelViewpoint& v : views) {
        if (int(group.size()) >= params_.top_view_num || v.visible <= threshold) break;
        if (keep_distance && (v.position - vehicle).norm() < params_.min_candidate_dist_m) continue;
        group.push_back(v);
      }
      if (!group.empty()) return group;
    }
    return {views.front()};
  }

  /// The viewpoints to try, best first: the refined next viewpoint (or the tour's first top
  /// viewpoint without refinement), then the top viewpoints of the clusters after it.
  std::vector<Choice> nextViewpoints(const std::vector<const mapping::TrackedFrontier*>& active, const Tour& tour,
                                     const VehicleState& vehicle, const Eigen::Vector3d& motion,
                                     FreeSpaceLengths& grid) const {
    std::vector<Choice> choices;
    const auto cluster = [&](std::size_t k) { return active[std::size_t(tour.order[k] - 1)]; };
    if (params_.refine_local) {
      std::vector<const mapping::TrackedFrontier*> refined;
      const std::size_t knum = std::min(tour.order.size(), std::size_t(params_.refined_num));
      for (std::size_t k = 0; k < knum; ++k) {
        refined.push_back(cluster(k));
        const bool far = (topViewpoint(*cluster(k), vehicle.position).position - vehicle.position).norm() > params_.refined_radius_m;
        if (far && refined.size() >= 2) break;
      }
      std::vector<std::vector<FuelViewpoint>> groups;
      for (const auto* c : refined) groups.push_back(refinementGroup(*c, vehicle.position));
      const RefineLeg leg = [&](int g, const FuelViewpoint* from, const FuelViewpoint& to) {
        const Eigen::Vector3d a = from ? from->position : vehicle.position;
        const auto* next = refined[std::size_t(g + 1)];
        // A blocked leg is costed through the clusters' best viewpoints, whose paths the tour has.
        double length = (to.position - a).norm();
        if (!grid.straight(a, to.position)) {
          const double into = (to.position - views_.at(next->id).front().position).norm();
          length = from ? (a - views_.at(refined[std::size_t(g)]->id).front().position).norm() +
                              knownPairLength(*refined[std::size_t(g)], *next) + into
                        : vehicleLength(next, active, tour) + into;
        }
        return fuelLegCost(length, a, from ? from->yaw : vehicle.yaw, to.position, to.yaw,
                           from ? Eigen::Vector3d::Zero() : motion, planning_.limits, params_.w_dir);
      };
      std::size_t first = 0;
      if (refined.size() == 1) {
        // FUEL's single-cluster case: the cheapest of its top viewpoints from the vehicle.
        for (std::size_t j = 1; j < groups[0].size(); ++j)
          if (leg(-1, nullptr, groups[0][j]) < leg(-1, nullptr, groups[0][first])) first = j;
      } else {
        first = std::size_t(refineLocalTour(groups, leg).front());
      }
      choices.push_back({groups[0][first], refined[0]});
    } else {
      choices.push_back({topViewpoint(*cluster(0), vehicle.position), cluster(0)});
    }
    for (std::size_t k = 1; k < tour.order.size() && int(choices.size()) < params_.path_attempts; ++k)
      choices.push_back({topViewpoint(*cluster(k), vehicle.position), cluster(k)});
    return choices;
  }

  /// The tour's path length from the vehicle to `c`'s best viewpoint.
  double vehicleLength(const mapping::TrackedFrontier* c, const std::vector<const mapping::TrackedFrontier*>& active,
                       const Tour& tour) const {
    const auto it = std::find(active.begin(), active.end(), c);
    return tour.vehicle_length[std::size_t(it - active.begin()) + 1];
  }

  double knownPairLength(const mapping::TrackedFrontier& a, const mapping::TrackedFrontier& b) const {
    return pairs_.at(std::minmax(a.id, b.id));
  }

  /// The direction the vehicle arrived in at `position` along the route planned last (zero
  /// when it is not at one of that route's waypoints): in the rest-to-rest model our vehicle
  /// stops at every waypoint, FUEL's flies on, and its velocity would point this way.
  Eigen::Vector3d arrivalMotion(const Eigen::Vector3d& position) const {
    const std::vector<planning::Waypoint>& w = flown_.route.waypoints;
    for (std::size_t i = 1; i < w.size(); ++i) {
      if ((w[i].position - position).norm() > 1e-2) continue;
      for (std::size_t j = i; j-- > 0;)
        if ((w[i].position - w[j].position).norm() > 1e-3) return (w[i].position - w[j].position).normalized();
    }
    return Eigen::Vector3d::Zero();
  }

  config::FuelStrategyParams params_;
  planning::PlanningParams planning_;
  SensorView view_;
  std::optional<mapping::FrontierStructure> fis_;
  std::unordered_map<std::uint64_t, std::vector<FuelViewpoint>> views_;  ///< per cluster, best first
  std::unordered_set<std::uint64_t> sampled_;  ///< clusters whose viewpoints were sampled
  std::unordered_set<std::uint64_t> unreachable_;  ///< clusters whose chosen viewpoint no path reached
  /// Path lengths between clusters' best viewpoints by (smaller id, larger id), m.
  std::map<std::pair<std::uint64_t, std::uint64_t>, double> pairs_;
  Flown flown_, flown_before_;
  std::optional<FreeSpaceLengths> grid_;
  std::uint64_t grid_revision_ = 0;
};

}  // namespace

std::unique_ptr<ExplorationStrategy> makeFuelStrategy(const config::MissionConfig& config) {
  return std::make_unique<FuelStrategy>(config.fuel, config.planning, SensorView::of(config));
}

}  // namespace mission
