#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <future>
#include <optional>
#include <stdexcept>

#include "frontier_strategy.hpp"
#include "mission/unknown_in_view.hpp"
#include "nbv/generator.hpp"
#include "planning/route_planner.hpp"
#include "stopwatch.hpp"

namespace mission {

namespace {

/// The mission's planning parameters as this strategy's routes take them.
planning::PlanningParams forRoutes(planning::PlanningParams p, const config::ParticleStrategyParams& particle) {
  p.flown_nbvs = particle.route_nbvs;
  p.gain_rate_drop_ratio = particle.gain_rate_drop_ratio;
  p.first_goal_by_gain_rate = particle.first_goal_by_gain_rate;
  return p;
}

/// The backend as the configuration names it (before a generator has chosen).
std::string askedFor(nbv::Backend b) {
  return b == nbv::Backend::Cpu ? "cpu" : b == nbv::Backend::Cuda ? "cuda" : "auto";
}

/// Particle NBVs first; frontiers where the particles find nothing worth the flight. The
/// route is flown up to its first route_nbvs NBVs (a receding horizon), and a gap is not flown
/// to twice, nor when its view shows no unknown space any more, nor for a few rounds after
/// the route found no path to it.
class ParticleStrategy : public ExplorationStrategy {
 public:
  ParticleStrategy(const config::MissionConfig& config, const Eigen::AlignedBox3d& box)
      : params_(config.particle),
        min_gain_(config.mission.min_gain_threshold),
        planning_(forRoutes(config.planning, config.particle)),
        fallback_(config.frontier, planning_),
        unknown_in_view_(params_.view_gain_rays, params_.view_gain_range_m, box, params_.view_gain_max_elevation_deg),
        box_{box.min().cast<float>(), box.max().cast<float>()},
        pour_box_(box_),
        generator_(params_.nbv_goals && params_.pour_margin_m <= 0.0
                       ? nbv::NbvGenerator::create(params_.backend, params_.simulation, box_)
                       : nullptr) {
    const double height = box.sizes().z(), lift = params_.simulation.view_lift;
    if (params_.nbv_goals && height < lift) {
      spdlog::warn("particle: the box is {:.1f} m tall, less than particle.simulation.view_lift_m ({:.1f} m) above a gap "
                   "on its floor: no NBV view fits in it, so the routes fly frontier goals only{}; for a low box (a "
                   "storey) lower view_lift_m and view_lift_max_m (bench/explore_indoor.yaml)",
                   height, lift, params_.frontier_goals > 0 || params_.frontier_fallback ? "" : " (and there are none)");
    }
  }

  std::string name() const override { return "particle"; }
  std::string backend() const override {
    if (!params_.nbv_goals) return "none (particle.nbv_goals: false)";
    return (generator_ ? generator_->backendName() : askedFor(params_.backend) + " (no pour yet)") + fell_back_;
  }
  bool readsFrontiers() const override { return params_.frontier_goals > 0 || params_.frontier_fallback; }
  double viewSweepDeg() const override { return params_.view_sweep_deg; }
  bool sweepsOnArrival() const override { return params_.view_sweep_on_arrival; }

  StrategyPlan plan(MapState& state, const VehicleState& vehicle) override {
    StrategyPlan out;
    Stopwatch watch;
    ++round_;
    visited_before_plan_ = visited_.size();
    unreachable_before_plan_ = unreachable_.size();
    resting_before_plan_ = resting_.size();
    fell_back_this_plan_ = false;
    // The frontier goals are made ready for the route. They read the map and its frontiers
    // alone, so they are made beside the NBV round, which reads neither (on the GPU backend
    // the host would only wait there); "frontiers" is the time the round waits for them after.
    std::future<void> frontiers;
    std::vector<nbv::Viewpoint> frontier_goals;
    if (params_.frontier_goals > 0) {
      frontiers = std::async(std::launch::async, [&] { frontier_goals = frontierGoals(state, vehicle); });
    }
    const bool simulated = params_.nbv_goals && latePhase();
    // An early round leaves the new colliders in the cloud: the first late round hands them all
    // over at once (the generator's column spans are then recomputed once, not every round).
    const nbv::NbvResult result = simulated ? particleNbvs(state, vehicle, watch, out) : nbv::NbvResult{};
    if (frontiers.valid()) {
      frontiers.get();
      out.compute_ms["frontiers"] = watch.lap();
      notePhase(frontier_goals);
    }

    // Worth flying to: enough particles, a gap not flown to before, a view that still shows
    // unknown space. Frontier goals rank after the NBVs.
    std::vector<nbv::Viewpoint> worth;
    for (const nbv::Viewpoint& v : result.viewpoints) {
      if (v.gain >= min_gain_ && !leftOut(v.gap)) worth.push_back(v);
    }
    if (params_.nbv_view == config::NbvView::Beside) placeBeside(state, worth);
    if (params_.min_unknown_in_view > 0.0 || params_.route_by_unknown_in_view) {
      worth = seeingUnknown(state.map, std::move(worth));
    }
    const int first_frontier_rank = static_cast<int>(result.viewpoints.size()) + 1;
    for (std::size_t k = 0; k < frontier_goals.size(); ++k) {
      frontier_goals[k].rank = first_frontier_rank + static_cast<int>(k);
      worth.push_back(frontier_goals[k]);
    }
    const bool weighed = params_.gap_weight > 0.0 && lateRound(frontier_goals);
    if (weighed) weighByGaps(state.map, result.viewpoints, worth);
    out.compute_ms["view gain"] = watch.lap();
    out.best_gain = result.viewpoints.empty() ? 0.0 : result.viewpoints.front().gain;
    out.viewpoints = result.viewpoints;
    if (!worth.empty()) {
      const planning::RoutePlan route =
          planning::planRoute(state.collision, vehicle.position, vehicle.yaw, worth, planning_);
      // The route by its stages: fixing view positions, the legs between them, the order
      // (with the vehicle's first leg planned) and the timing.
      const double route_ms = watch.lap();
      out.compute_ms["route goals"] = route.timings.goals_ms;
      out.compute_ms["route legs"] = route.timings.paths_ms;
      out.compute_ms["route order"] = route_ms - route.timings.goals_ms - route.timings.paths_ms;
      out.route = route.route;
      out.goal = !route.order.empty() && route.order.front() >= first_frontier_rank ? "frontier" : "nbvs";
      remember(route, worth);
      out.note = std::to_string(route.ordered) + " of " + std::to_string(worth.size()) + " NBVs ordered, " +
                 std::to_string(route.order.size()) + " flown to (" +
                 (simulated ? result.backend + ", " + std::to_string(result.steps) + " steps" + pourNote()
                            : params_.nbv_goals ? "no particles: early phase" : "no particles") +
                 (weighed ? ", goals weighed by the gaps" : "") + ")";
    }
    if (!out.empty()) return out;
    if (!params_.frontier_fallback) {
      out.note = "no NBV worth flying to (gain, gaps flown to or found unreachable, unknown in view)";
      return out;
    }
    fell_back_this_plan_ = true;
    StrategyPlan frontier = fallback_.plan(state, vehicle);
    for (const auto& [stage, ms] : frontier.compute_ms) out.compute_ms[stage] += ms;
    out.note = (frontier.empty() ? "no NBV worth flying to, and " : "no NBV worth flying to: ") + frontier.note;
    out.route = std::move(frontier.route);
    out.goal = frontier.goal;
    return out;
  }

 private:

  /// This round's particle NBVs, the round's colliders (and a fresh pour over a new sub-box)
  /// and simulation timed into `out`. A backend that fails is replaced by the CPU's.
  nbv::NbvResult particleNbvs(MapState& state, const VehicleState& vehicle, Stopwatch& watch, StrategyPlan& out) {
    nbv::NbvResult result;
    try {
      if (round_ == params_.inject_backend_failure_round) {
        throw std::runtime_error("injected backend failure (particle.inject_backend_failure_round)");
      }
      if (const std::optional<nbv::Box> pour = newPourBox()) {
        pourOver(state, params_.backend, *pour);
      } else {
        generator_->addColliders(state.cloud.takeNewColliderPoints());
      }
      out.compute_ms["colliders"] = watch.lap();
      result = generator_->run(vehicle.position.cast<float>());
    } catch (const std::runtime_error& e) {
      fallBackToCpu(state, e.what());
      result = generator_->run(vehicle.position.cast<float>());
    }
    out.compute_ms["nbv"] = watch.lap();
    return result;
  }

  /// Whether this round simulates (simulate_below_unknown): the previous round's frontier goals
  /// all saw fewer unknown cells than the limit, or there was none; never in the first round.
  bool latePhase() const {
    const double limit = params_.simulate_below_unknown;
    if (limit <= 0.0 || params_.frontier_goals == 0) return true;
    return round_ > 1 && last_frontier_unknown_ < limit;
  }

  /// Notes what this round's frontier goals tell the next: the most unknown one of them saw
  /// (0 with none), and the region they cover in x and y (pour_margin_m).
  void notePhase(const std::vector<nbv::Viewpoint>& goals) {
    last_frontier_unknown_ = 0.0;
    frontier_extent_.setEmpty();
    for (const nbv::Viewpoint& g : goals) {
      last_frontier_unknown_ = std::max(last_frontier_unknown_, static_cast<double>(g.gain));
      frontier_extent_.extend(g.gap.head<2>());
      frontier_extent_.extend(g.view_position.head<2>());
    }
  }

  /// The sub-box to pour the particles over afresh this round, if any: the previous round's
  /// frontier goals widened by pour_margin_m, within the box, its whole height; nullopt while
  /// the one poured over still holds it and is no more than twice its area. Without frontier
  /// goals to go by, the whole box.
  std::optional<nbv::Box> newPourBox() const {
    if (params_.pour_margin_m <= 0.0) return std::nullopt;
    nbv::Box wanted = box_;
    if (!frontier_extent_.isEmpty()) {
      const Eigen::Vector2f margin = Eigen::Vector2f::Constant(static_cast<float>(params_.pour_margin_m));
      wanted.min.head<2>() = (frontier_extent_.min() - margin).cwiseMax(box_.min.head<2>());
      wanted.max.head<2>() = (frontier_extent_.max() + margin).cwiseMin(box_.max.head<2>());
    }
    if (!generator_) return wanted;
    const Eigen::AlignedBox2f held(pour_box_.min.head<2>(), pour_box_.max.head<2>());
    const Eigen::AlignedBox2f next(wanted.min.head<2>(), wanted.max.head<2>());
    if (held.contains(next) && 2.0f * next.volume() >= held.volume()) return std::nullopt;
    return wanted;
  }

  /// A new generator over `pour` (fresh particles at the box's density) given every collider
  /// the cloud holds (those outside `pour` are dropped).
  void pourOver(MapState& state, nbv::Backend backend, const nbv::Box& pour) {
    nbv::SimulationParams sim = params_.simulation;
    if (params_.pour_margin_m > 0.0) {
      const float share = (pour.max - pour.min).head<2>().prod() / (box_.max - box_.min).head<2>().prod();
      sim.particle_count = std::max(params_.pour_min_particles,
                                    static_cast<std::uint32_t>(std::lround(share * sim.particle_count)));
    }
    generator_.reset();
    generator_ = nbv::NbvGenerator::create(backend, sim, pour);
    pour_box_ = pour;
    pour_particles_ = sim.particle_count;
    state.cloud.takeNewColliderPoints();
    generator_->addColliders(state.cloud.colliderPoints());
  }

  /// ", 3120 particles over 28 x 36 m" where the particles pour over a sub-box.
  std::string pourNote() const {
    if (params_.pour_margin_m <= 0.0) return "";
    const Eigen::Vector3f size = pour_box_.max - pour_box_.min;
    return ", " + std::to_string(pour_particles_) + " particles over " + std::to_string(std::lround(size.x())) +
           " x " + std::to_string(std::lround(size.y())) + " m";
  }

  /// Whether gap_weight applies this round: every frontier goal sees fewer unknown cells than
  /// gap_weight_max_unknown (their gains are that count), or that limit is 0.
  bool lateRound(const std::vector<nbv::Viewpoint>& frontier_goals) const {
    const double limit = params_.gap_weight_max_unknown;
    return limit <= 0.0 || std::all_of(frontier_goals.begin(), frontier_goals.end(),
                                       [&](const nbv::Viewpoint& g) { return g.gain < limit; });
  }

  /// Each goal's gain (the unknown its view shows) times 1 + gap_weight x the share of this
  /// round's particle gain through gaps its view sees (within view_gain_range_m, in line of
  /// sight). Gaps left out (flown to, unreachable) do not count.
  void weighByGaps(const mapping::OccupancyMap& map, const std::vector<nbv::Viewpoint>& nbvs,
                   std::vector<nbv::Viewpoint>& goals) const {
    std::vector<const nbv::Viewpoint*> gaps;
    double total = 0.0;
    for (const nbv::Viewpoint& v : nbvs) {
      if (leftOut(v.gap)) continue;
      gaps.push_back(&v);
      total += v.gain;
    }
    if (total <= 0.0) return;
    const double range2 = params_.view_gain_range_m * params_.view_gain_range_m;
    for (nbv::Viewpoint& g : goals) {
      const Eigen::Vector3d view = g.view_position.cast<double>();
      double seen = 0.0;
      for (const nbv::Viewpoint* v : gaps) {
        const Eigen::Vector3d gap = v->gap.cast<double>();
        if ((gap - view).squaredNorm() < range2 && planning::seesGap(map, view, gap)) seen += v->gain;
      }
      g.gain *= 1.0 + params_.gap_weight * seen / total;
    }
  }

  /// nbv_view beside: each NBV's view moved to where a frontier goal at its gap would stand,
  /// facing the gap; kept above the gap where there is no such position.
  void placeBeside(MapState& state, std::vector<nbv::Viewpoint>& nbvs) const {
    const planning::PathPlanner planner(state.collision, planning_);
    std::vector<std::future<std::optional<nbv::Viewpoint>>> placing;
    for (const nbv::Viewpoint& v : nbvs) {
      placing.push_back(std::async(std::launch::async, [this, &state, &planner, gap = v.gap.cast<double>()] {
        return frontierGoal(state.map, planner, gap);
      }));
    }
    for (std::size_t k = 0; k < nbvs.size(); ++k) {
      if (const std::optional<nbv::Viewpoint> beside = placing[k].get()) {
        nbvs[k].view_position = beside->view_position;
        nbvs[k].yaw = beside->yaw;
      }
    }
  }

  /// The views that still show min_unknown_in_view unknown cells (with route_by_unknown_in_view
  /// their gain becomes that count), in order. One task per view: each casts hundreds of rays.
  std::vector<nbv::Viewpoint> seeingUnknown(const mapping::OccupancyMap& map, std::vector<nbv::Viewpoint> views) const {
    std::vector<std::future<double>> unknown;
    for (const nbv::Viewpoint& v : views) {
      unknown.push_back(std::async(std::launch::async, [this, &map, p = v.view_position.cast<double>()] {
        return unknown_in_view_.count(map, p);
      }));
    }
    std::vector<nbv::Viewpoint> seeing;
    for (std::size_t k = 0; k < views.size(); ++k) {
      const double u = unknown[k].get();
      if (u < params_.min_unknown_in_view) continue;
      if (params_.route_by_unknown_in_view) views[k].gain = u;
      seeing.push_back(views[k]);
    }
    return seeing;
  }

  /// The frontier goals of this round, ready for the route, ranks still to be given: spread
  /// over the map, passing over cells near gaps flown to or left to rest; each seen from the
  /// free position nearest its cell that sees it (as the route would move it) and weighed by
  /// the unknown that view shows. A cell that gives no goal rests too, so that its cube offers
  /// another cell next round rather than the same one again.
  std::vector<nbv::Viewpoint> frontierGoals(MapState& state, const VehicleState& vehicle) {
    const planning::PathPlanner planner(state.collision, planning_);
    std::vector<Eigen::Vector3d> cells = fallback_.spreadGoals(state, vehicle.position, params_.frontier_goals,
                                                               params_.frontier_goal_spacing_m, keptOut(true));
    std::vector<std::future<std::optional<nbv::Viewpoint>>> placing;
    for (const Eigen::Vector3d& cell : cells) {
      placing.push_back(std::async(std::launch::async, [this, &state, &planner, cell] {
        return frontierGoal(state.map, planner, cell);
      }));
    }
    std::vector<nbv::Viewpoint> placed;
    for (auto& p : placing) {
      if (std::optional<nbv::Viewpoint> goal = p.get()) placed.push_back(*goal);
    }
    std::vector<nbv::Viewpoint> goals = seeingUnknown(state.map, std::move(placed));
    for (const Eigen::Vector3d& cell : cells) {
      const auto gives = [&](const nbv::Viewpoint& g) { return g.gap == cell.cast<float>(); };
      if (std::none_of(goals.begin(), goals.end(), gives)) resting_.push_back({cell.cast<float>(), round_});
    }
    return goals;
  }

  /// A frontier cell as a goal, facing it from frontier_goal_standoff_m out on its free side
  /// (the free position within goal_search_radius_m nearest there that sees it), else from
  /// the free position within that radius nearest the cell; nullopt where there is none.
  std::optional<nbv::Viewpoint> frontierGoal(const mapping::OccupancyMap& map, const planning::PathPlanner& planner,
                                             const Eigen::Vector3d& cell) const {
    const double radius = planning_.goal_search_radius_m;
    const double standoff = params_.frontier_goal_standoff_m;
    const Eigen::Vector3d out = standoff > 0.0 ? Eigen::Vector3d(cell + standoff * awayFromUnknown(map, cell)) : cell;
    std::vector<Eigen::Vector3d> view = planning::viewCandidates(planner, out, cell, radius, 1);
    if (view.empty() && out != cell) view = planning::viewCandidates(planner, cell, cell, radius, 1);
    if (view.empty()) return std::nullopt;
    nbv::Viewpoint v;
    v.gap = cell.cast<float>();
    v.view_position = view.front().cast<float>();
    v.yaw = static_cast<float>(planning::yawFacing(view.front(), cell, v.yaw));
    return v;
  }

  /// The unit direction from a cell's unknown neighbours (of its 26) to the cell: out of the
  /// unseen surface or space it borders. Zero where they cancel out.
  static Eigen::Vector3d awayFromUnknown(const mapping::OccupancyMap& map, const Eigen::Vector3d& cell) {
    const double step = map.resolution();
    Eigen::Vector3d away = Eigen::Vector3d::Zero();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Eigen::Vector3d d(dx, dy, dz);
          if ((dx || dy || dz) && map.occupancy(cell + step * d) == mapping::Occupancy::Unknown) away -= d.normalized();
        }
    return away.norm() > 1e-9 ? away.normalized() : Eigen::Vector3d::Zero();
  }

  /// A backend that failed (a GPU lost mid-run) is replaced by the CPU backend over the same
  /// box, given every collider point the cloud holds; the particles start afresh, and later
  /// pours run on the CPU.
  void fallBackToCpu(MapState& state, const std::string& why) {
    const std::string failed = generator_ ? generator_->backendName() : askedFor(params_.backend);
    spdlog::error("round {}: backend {} failed ({}); carrying on with the CPU backend", round_, failed, why);
    params_.backend = nbv::Backend::Cpu;
    pourOver(state, nbv::Backend::Cpu, pour_box_);
    fell_back_ = " (after " + failed + " failed at round " + std::to_string(round_) + ")";
  }

  void forgetLatestPlan() override {
    visited_.resize(visited_before_plan_);
    unreachable_.resize(unreachable_before_plan_);
    resting_.resize(resting_before_plan_);
    if (fell_back_this_plan_) fallback_.forgetLatestPlan();
  }

  /// A gap not to fly to this round: near one flown to, or one found unreachable within the
  /// last unreachable_rest_rounds rounds.
  bool leftOut(const Eigen::Vector3f& gap) const {
    const std::vector<mapping::FrontierTracker::Ball> balls = keptOut(false);
    return std::any_of(balls.begin(), balls.end(),
                       [&](const mapping::FrontierTracker::Ball& b) { return b.contains(gap.cast<double>()); });
  }

  /// The space around gaps not to fly to this round (leftOut), and with `resting_cells`
  /// around the frontier cells that gave no goal within the last unreachable_rest_rounds rounds.
  std::vector<mapping::FrontierTracker::Ball> keptOut(bool resting_cells) const {
    std::vector<mapping::FrontierTracker::Ball> balls;
    const double r = params_.visited_gap_radius_m;
    for (const Eigen::Vector3f& v : visited_) balls.push_back({v.cast<double>(), r});
    const auto rest = [&](const std::vector<RestingGap>& list) {
      for (const RestingGap& u : list)
        if (round_ - u.round <= params_.unreachable_rest_rounds) balls.push_back({u.gap.cast<double>(), r});
    };
    rest(unreachable_);
    if (resting_cells) rest(resting_);
    return balls;
  }

  /// Notes the gaps of the goals the route flies to and of those it found no path to.
  void remember(const planning::RoutePlan& route, const std::vector<nbv::Viewpoint>& goals) {
    const auto gapOf = [&](int rank) {
      return std::find_if(goals.begin(), goals.end(), [&](const nbv::Viewpoint& v) { return v.rank == rank; })->gap;
    };
    for (const planning::Waypoint& w : route.route.waypoints) {
      if (w.nbv_rank) visited_.push_back(gapOf(*w.nbv_rank));
    }
    for (const planning::DroppedNbv& d : route.dropped) {
      if (d.unreachable) unreachable_.push_back({gapOf(d.rank), round_});
    }
  }

  config::ParticleStrategyParams params_;
  double min_gain_;
  planning::PlanningParams planning_;
  FrontierStrategy fallback_;
  UnknownInView unknown_in_view_;
  nbv::Box box_;
  nbv::Box pour_box_;  ///< the box the particles are poured over (box_ unless pour_margin_m)
  std::uint32_t pour_particles_ = 0;  ///< particles poured over pour_box_ (pour_margin_m)
  std::unique_ptr<nbv::NbvGenerator> generator_;
  int round_ = 0;
  double last_frontier_unknown_ = 0.0;  ///< the most unknown the latest round's frontier goals saw
  Eigen::AlignedBox2f frontier_extent_;  ///< the latest round's frontier goals in x and y (empty: none)
  std::vector<Eigen::Vector3f> visited_;  ///< gaps of the NBVs flown to
  struct RestingGap {
    Eigen::Vector3f gap;
    int round;  ///< left to rest from
  };
  std::vector<RestingGap> unreachable_;  ///< gaps the route found no path to
  std::vector<RestingGap> resting_;      ///< frontier cells that gave no goal
  std::size_t visited_before_plan_ = 0, unreachable_before_plan_ = 0, resting_before_plan_ = 0;  ///< sizes before the latest plan
  bool fell_back_this_plan_ = false;  ///< the latest plan is the frontier fallback's
  std::string fell_back_;  ///< said in backend() once the CPU took over
};

}  // namespace

std::unique_ptr<ExplorationStrategy> makeParticleStrategy(const config::MissionConfig& config,
                                                          const Eigen::AlignedBox3d& box) {
  return std::make_unique<ParticleStrategy>(config, box);
}

}  // namespace mission
