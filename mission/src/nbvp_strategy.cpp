// Bircher et al.'s receding-horizon NBV planner (ethz-asl/nbvplanner), as a baseline in our
// loop: an RRT in known free space around the vehicle, node gain = unknown cells in view,
// branch value = sum of gain * exp(-lambda * distance), fly the first edge of the best branch.
#include <cmath>
#include <random>
#include <unordered_set>

#include "mission/strategies.hpp"
#include "planning/path_planner.hpp"
#include "planning/trajectory.hpp"
#include "stopwatch.hpp"

namespace mission {

namespace {

struct TreeNode {
  Eigen::Vector3d position;
  int parent = -1;
  double distance = 0.0;  ///< path length from the root, m
  double value = 0.0;     ///< discounted gain summed along the branch
};

class NbvpStrategy : public ExplorationStrategy {
 public:
  NbvpStrategy(NbvpStrategyParams params, planning::PlanningParams planning, std::uint64_t seed)
      : params_(params), planning_(std::move(planning)), rng_(seed) {
    directions_ = sphereDirections(params_.gain_rays);
  }

  std::string name() const override { return "nbvp"; }

  StrategyPlan plan(MapState& state, const VehicleState& vehicle) override {
    StrategyPlan out;
    Stopwatch watch;
    const planning::PathPlanner planner(state.collision, planning_);
    std::vector<TreeNode> tree = growTree(planner, state.box, vehicle.position);
    out.compute_ms["tree"] = watch.lap();

    int best = 0;
    for (std::size_t i = 1; i < tree.size(); ++i) {
      const TreeNode& parent = tree[tree[i].parent];
      tree[i].value = parent.value + unknownInView(state.map, tree[i].position) *
                                         std::exp(-params_.lambda * tree[i].distance);
      if (tree[i].value > tree[best].value) best = static_cast<int>(i);
    }
    out.compute_ms["gain"] = watch.lap();
    out.best_gain = tree[best].value;
    if (best == 0 || out.best_gain < params_.min_gain) {
      out.note = "best branch gains " + std::to_string(out.best_gain) + " unknown cells";
      return out;
    }
    int first = best;  // the first edge of the best branch
    while (tree[first].parent != 0) first = tree[first].parent;
    const Eigen::Vector3d goal = tree[first].position;
    const Eigen::Vector3d heading = goal - vehicle.position;
    const double yaw = std::atan2(heading.y(), heading.x());
    out.route = planning::startRoute(vehicle.position, vehicle.yaw);
    planning::appendLeg(out.route, {vehicle.position, goal}, yaw, std::nullopt, planning_.limits);
    out.note = "first edge of a branch gaining " + std::to_string(out.best_gain);
    return out;
  }

 private:
  std::vector<TreeNode> growTree(const planning::PathPlanner& planner,
                                 const Eigen::AlignedBox3d& box, const Eigen::Vector3d& root) {
    std::vector<TreeNode> tree{{root, -1, 0.0, 0.0}};
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const int attempts = params_.tree_nodes * 20;
    for (int a = 0; a < attempts && static_cast<int>(tree.size()) <= params_.tree_nodes; ++a) {
      Eigen::Vector3d sample(unit(rng_), unit(rng_), unit(rng_));
      if (sample.squaredNorm() > 1.0) continue;
      sample = root + params_.tree_radius_m * sample;
      if (!box.contains(sample)) continue;
      int nearest = 0;
      for (std::size_t i = 1; i < tree.size(); ++i) {
        if ((tree[i].position - sample).squaredNorm() <
            (tree[nearest].position - sample).squaredNorm()) {
          nearest = static_cast<int>(i);
        }
      }
      Eigen::Vector3d step = sample - tree[nearest].position;
      if (step.norm() > params_.max_edge_m) step *= params_.max_edge_m / step.norm();
      const Eigen::Vector3d node = tree[nearest].position + step;
      if (step.norm() < 0.5 || !planner.isValid(node) ||
          !planner.isMotionValid(tree[nearest].position, node)) {
        continue;
      }
      tree.push_back({node, nearest, tree[nearest].distance + step.norm(), 0.0});
    }
    return tree;
  }

  /// Distinct unknown cells the rays from `p` pass before they hit an occupied cell.
  double unknownInView(const mapping::OccupancyMap& map, const Eigen::Vector3d& p) const {
    const double step = map.resolution();
    std::unordered_set<std::uint64_t> seen;
    for (const Eigen::Vector3d& d : directions_) {
      for (double r = step; r < params_.gain_range_m; r += step) {
        const Eigen::Vector3d q = p + r * d;
        const mapping::Occupancy occ = map.occupancy(q);
        if (occ == mapping::Occupancy::Occupied) break;
        if (occ == mapping::Occupancy::Unknown) seen.insert(cellKey(q, step));
      }
    }
    return static_cast<double>(seen.size());
  }

  static std::uint64_t cellKey(const Eigen::Vector3d& q, double cell) {
    const auto c = [&](double v) { return static_cast<std::uint64_t>(std::floor(v / cell) + (1 << 20)); };
    return (c(q.x()) << 42) | (c(q.y()) << 21) | c(q.z());
  }

  /// Evenly spread unit vectors (Fibonacci sphere).
  static std::vector<Eigen::Vector3d> sphereDirections(int n) {
    std::vector<Eigen::Vector3d> dirs;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / n;
      const double r = std::sqrt(1.0 - z * z);
      dirs.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
    }
    return dirs;
  }

  NbvpStrategyParams params_;
  planning::PlanningParams planning_;
  std::mt19937_64 rng_;
  std::vector<Eigen::Vector3d> directions_;
};

}  // namespace

std::unique_ptr<ExplorationStrategy> makeNbvpStrategy(const MissionConfig& config) {
  return std::make_unique<NbvpStrategy>(config.nbvp, config.planning, config.mission.seed);
}

}  // namespace mission
