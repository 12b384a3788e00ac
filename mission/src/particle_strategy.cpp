#include <algorithm>

#include "frontier_strategy.hpp"
#include "nbv/generator.hpp"
#include "planning/route_planner.hpp"
#include "stopwatch.hpp"

namespace mission {

namespace {

/// Particle NBVs first; frontiers where the particles find nothing worth the flight.
class ParticleStrategy : public ExplorationStrategy {
 public:
  ParticleStrategy(const MissionConfig& config, const Eigen::AlignedBox3d& box)
      : params_(config.particle),
        min_gain_(config.mission.min_gain_threshold),
        planning_(config.planning),
        fallback_(config.frontier, planning_),
        generator_(nbv::NbvGenerator::create(
            params_.backend, params_.simulation,
            nbv::Box{box.min().cast<float>(), box.max().cast<float>()})) {}

  std::string name() const override { return "particle"; }
  std::string backend() const override { return generator_->backendName(); }

  StrategyPlan plan(MapState& state, const VehicleState& vehicle) override {
    StrategyPlan out;
    Stopwatch watch;
    generator_->addColliders(state.cloud.takeNewColliderPoints());
    out.compute_ms["colliders"] = watch.lap();
    const nbv::NbvResult result = generator_->run(vehicle.position.cast<float>());
    out.compute_ms["nbv"] = watch.lap();

    std::vector<nbv::Viewpoint> worth;
    std::copy_if(result.viewpoints.begin(), result.viewpoints.end(), std::back_inserter(worth),
                 [&](const nbv::Viewpoint& v) { return v.gain >= min_gain_; });
    out.best_gain = result.viewpoints.empty() ? 0.0 : result.viewpoints.front().gain;
    out.viewpoints = result.viewpoints;
    if (!worth.empty()) {
      const planning::RoutePlan route =
          planning::planRoute(state.collision, vehicle.position, vehicle.yaw, worth, planning_);
      out.compute_ms["route"] = watch.lap();
      out.route = route.route;
      out.note = std::to_string(route.order.size()) + " of " + std::to_string(worth.size()) +
                 " NBVs routed (" + result.backend + ", " + std::to_string(result.steps) +
                 " steps)";
    }
    if (out.empty() && params_.frontier_fallback) {
      StrategyPlan frontier = fallback_.plan(state, vehicle);
      for (const auto& [stage, ms] : frontier.compute_ms) out.compute_ms[stage] += ms;
      if (!frontier.empty()) {
        out.route = std::move(frontier.route);
        out.note = "no NBV worth flying to: " + frontier.note;
      } else {
        out.note = "no NBV above the gain threshold and " + frontier.note;
      }
    } else if (out.empty()) {
      out.note = "no NBV above the gain threshold";
    }
    return out;
  }

 private:
  ParticleStrategyParams params_;
  double min_gain_;
  planning::PlanningParams planning_;
  FrontierStrategy fallback_;
  std::unique_ptr<nbv::NbvGenerator> generator_;
};

}  // namespace

std::unique_ptr<ExplorationStrategy> makeParticleStrategy(const MissionConfig& config,
                                                          const Eigen::AlignedBox3d& box) {
  return std::make_unique<ParticleStrategy>(config, box);
}

}  // namespace mission
