#include "planning/path_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

Eigen::Vector3d toEigen(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1], v->values[2]};
}

void fromEigen(const Eigen::Vector3d& p, ob::State* s) {
  auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  for (int k = 0; k < 3; ++k) v->values[k] = p[k];
}

std::string str(const Eigen::Vector3d& p) {
  std::ostringstream o;
  o << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return o.str();
}

/// Uniform sampling with this query's own seed (OMPL's default draws from a global seed
/// sequence, which depends on the order threads create their samplers).
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

class SeededRRTConnect : public og::RRTConnect {
 public:
  SeededRRTConnect(const ob::SpaceInformationPtr& si, std::uint32_t seed) : RRTConnect(si) {
    rng_.setLocalSeed(seed);
  }
};

class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

/// Motions are straight segments checked by the collision model (an exact capsule sweep for a
/// sphere vehicle, samples at the motion resolution otherwise).
class ModelMotionValidator : public ob::MotionValidator {
 public:
  ModelMotionValidator(ob::SpaceInformation* si, const PathPlanner& planner)
      : MotionValidator(si), planner_(planner) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = planner_.isMotionValid(toEigen(s1), toEigen(s2));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    const Eigen::Vector3d a = toEigen(s1), b = toEigen(s2);
    const int n = std::max(1, int(std::ceil((b - a).norm() / planner_.motionResolution())));
    int i = 1;
    while (i < n && planner_.isMotionValid(a, a + (b - a) * (double(i) / n))) ++i;
    last_valid.second = double(i - 1) / n;
    if (last_valid.first != nullptr) fromEigen(a + (b - a) * last_valid.second, last_valid.first);
    return false;
  }

 private:
  const PathPlanner& planner_;
};

ob::PlannerPtr makePlanner(const PlanningParams& p, const ob::SpaceInformationPtr& si,
                           std::uint32_t seed) {
  if (p.planner == "InformedRRTstar") {
    auto planner = std::make_shared<og::InformedRRTstar>(si);
    planner->setRange(p.range_m);
    return planner;
  }
  if (p.planner == "BITstar") return std::make_shared<og::BITstar>(si, "kBITstar");  // k-nearest BIT*
  auto planner = std::make_shared<SeededRRTConnect>(si, seed);
  planner->setRange(p.range_m);
  return planner;
}

}  // namespace

double pathLength(const Path& path) {
  double l = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

PathPlanner::PathPlanner(const mapping::CollisionModel& model, PlanningParams params)
    : model_(model), params_(std::move(params)) {
  params_.validate(model_.resolution());
  resolution_ = params_.motionResolution(model_.resolution());
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);  // OMPL's per-query chatter is not news
}

bool PathPlanner::inBox(const Eigen::Vector3d& p) const {
  return (p.array() >= params_.box_min.array()).all() && (p.array() <= params_.box_max.array()).all();
}

bool PathPlanner::isValid(const Eigen::Vector3d& p) const { return inBox(p) && model_.isFree(p); }

bool PathPlanner::isMotionValid(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return inBox(a) && inBox(b) && model_.isSegmentFree(a, b, resolution_);
}

void PathPlanner::requireValid(const Eigen::Vector3d& p, const char* what) const {
  if (!p.allFinite() || !inBox(p)) {
    throw std::invalid_argument(std::string(what) + " " + str(p) + " is outside the planning box " +
                                str(params_.box_min) + " - " + str(params_.box_max));
  }
  if (!model_.isFree(p)) {
    throw std::invalid_argument(std::string(what) + " " + str(p) +
                                " is in collision (occupied or unknown space within the "
                                "vehicle's shape and safety margin)");
  }
}

std::optional<Path> PathPlanner::plan(const Eigen::Vector3d& start, const Eigen::Vector3d& goal) const {
  return plan(start, goal, params_.seed);
}

std::optional<Path> PathPlanner::plan(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                                      std::uint32_t seed) const {
  const std::atomic<bool> never{false};
  return plan(start, goal, seed, never);
}

std::optional<Path> PathPlanner::plan(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, std::uint32_t seed,
                                      const std::atomic<bool>& cancel) const {
  requireValid(start, "start");
  requireValid(goal, "goal");
  if (isMotionValid(start, goal)) return Path{start, goal};

  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int k = 0; k < 3; ++k) bounds.setLow(k, params_.box_min[k]), bounds.setHigh(k, params_.box_max[k]);
  space->setBounds(bounds);
  space->setStateSamplerAllocator(
      [seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, seed); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([this](const ob::State* s) { return isValid(toEigen(s)); });
  si->setMotionValidator(std::make_shared<ModelMotionValidator>(si.get(), *this));
  si->setup();

  ob::ScopedState<> s(space), g(space);
  fromEigen(start, s.get());
  fromEigen(goal, g.get());
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(s, g);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  ob::PlannerPtr planner = makePlanner(params_, si, seed);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const ob::PlannerStatus status = planner->solve(ob::plannerOrTerminationCondition(
      ob::timedPlannerTerminationCondition(params_.time_budget_s),
      ob::PlannerTerminationCondition([&cancel] { return cancel.load(std::memory_order_relaxed); })));
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return std::nullopt;

  auto& geometric = *pdef->getSolutionPath()->as<og::PathGeometric>();
  if (params_.simplify) {
    SeededSimplifier simplifier(si, seed);
    // Fixed effort (not time-limited), so the result depends on the seed only. One round of
    // shortcuts gets nearly all of the gain: on the urban benchmark, three rounds shortened the
    // flight by under 1 % for 50 % more planning time.
    simplifier.reduceVertices(geometric);
    simplifier.shortcutPath(geometric);
    simplifier.reduceVertices(geometric);
  }
  Path path;
  path.reserve(geometric.getStateCount());
  for (std::size_t i = 0; i < geometric.getStateCount(); ++i) {
    const Eigen::Vector3d p = toEigen(geometric.getState(i));
    if (path.empty() || (p - path.back()).norm() > 1e-9) path.push_back(p);
  }
  path.front() = start, path.back() = goal;
  return path;
}

}  // namespace planning
