// Bircher et al.'s receding-horizon NBV planner (ethz-asl/nbvplanner), as a baseline in our
// loop: an RRT in known free space over the box, node gain = unknown cells in view, branch
// value = sum of gain * exp(-lambda * distance), fly the first edge of the best branch.
#include <cmath>
#include <random>

#include "mission/strategies.hpp"
#include "mission/unknown_in_view.hpp"
#include "file_formats/number_text.hpp"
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

struct Tree {
  std::vector<TreeNode> nodes;
  int best = 0;            ///< the node that ends the best branch
  double most_seen = 0.0;  ///< the most unknown cells any node sees, undiscounted
  double gain_ms = 0.0;    ///< of the growth's wall time, what counting unknown cells took
};

class NbvpStrategy : public ExplorationStrategy {
 public:
  NbvpStrategy(config::NbvpStrategyParams params, planning::PlanningParams planning, std::uint64_t seed)
      : params_(params),
        planning_(std::move(planning)),
        rng_(seed),
        unknown_in_view_(params_.gain_rays, params_.gain_range_m,
                         Eigen::AlignedBox3d(planning_.box_min, planning_.box_max)) {}

  std::string name() const override { return "nbvp"; }
  double viewSweepDeg() const override { return params_.view_sweep_deg; }

  StrategyPlan plan(MapState& state, const VehicleState& vehicle) override {
    StrategyPlan out;
    Stopwatch watch;
    const planning::PathPlanner planner(state.collision, planning_);
    const Tree tree = growTree(planner, state.map, state.box, vehicle.position);
    out.compute_ms["tree"] = watch.lap() - tree.gain_ms;
    out.compute_ms["gain"] = tree.gain_ms;
    // The end of exploration is judged on what the nodes see, not on the discounted value:
    // exp(-lambda * d) makes any branch 20 m long worth almost nothing, however much it sees.
    if (tree.best == 0 || tree.most_seen < params_.min_gain) {
      out.note = "no node of a " + std::to_string(tree.nodes.size() - 1) + "-node tree sees " +
                 file_formats::formatNumber(params_.min_gain) + " unknown cells (at most " +
                 file_formats::formatNumber(tree.most_seen) + ")";
      return out;
    }
    out.best_gain = tree.nodes[tree.best].value;
    int first = tree.best;  // the first edge of the best branch
    while (tree.nodes[first].parent != 0) first = tree.nodes[first].parent;
    const Eigen::Vector3d goal = tree.nodes[first].position;
    const Eigen::Vector3d heading = goal - vehicle.position;
    const double yaw = std::atan2(heading.y(), heading.x());
    out.route = planning::startRoute(vehicle.position, vehicle.yaw);
    planning::appendLeg(out.route, {vehicle.position, goal}, yaw, std::nullopt, planning_.limits);
    out.note = "first edge of a branch gaining " + std::to_string(out.best_gain);
    out.goal = "branch";
    return out;
  }

 private:
  /// tree_nodes nodes, and more up to max_tree_nodes while none sees min_gain unknown cells.
  /// Samples are drawn over the whole box, as in Bircher's code: the tree then reaches the
  /// unknown beyond surroundings that are all known.
  Tree growTree(const planning::PathPlanner& planner, const mapping::OccupancyMap& map,
                const Eigen::AlignedBox3d& box, const Eigen::Vector3d& root) {
    Tree tree{{{root, -1, 0.0, 0.0}}};
    const auto grownEnough = [&] {
      const int n = static_cast<int>(tree.nodes.size()) - 1;
      return n >= params_.max_tree_nodes || (n >= params_.tree_nodes && tree.most_seen >= params_.min_gain);
    };
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int a = 0; a < params_.max_tree_nodes * 20 && !grownEnough(); ++a) {
      const Eigen::Vector3d sample =
          box.min() + box.sizes().cwiseProduct(Eigen::Vector3d(unit(rng_), unit(rng_), unit(rng_)));
      const int nearest = nearestNode(tree.nodes, sample);
      const Eigen::Vector3d from = tree.nodes[nearest].position;
      Eigen::Vector3d step = sample - from;
      if (step.norm() > params_.max_edge_m) step *= params_.max_edge_m / step.norm();
      if (step.norm() < 0.5 || !planner.isValid(from + step) || !planner.isMotionValid(from, from + step)) {
        continue;
      }
      TreeNode node{from + step, nearest, tree.nodes[nearest].distance + step.norm(), 0.0};
      Stopwatch count;
      const double seen = unknown_in_view_.count(map, node.position);
      tree.gain_ms += count.lap();
      node.value = tree.nodes[nearest].value + seen * std::exp(-params_.lambda * node.distance);
      tree.most_seen = std::max(tree.most_seen, seen);
      tree.nodes.push_back(node);
      if (node.value > tree.nodes[tree.best].value) tree.best = static_cast<int>(tree.nodes.size()) - 1;
    }
    return tree;
  }

  static int nearestNode(const std::vector<TreeNode>& nodes, const Eigen::Vector3d& p) {
    int nearest = 0;
    for (std::size_t i = 1; i < nodes.size(); ++i) {
      if ((nodes[i].position - p).squaredNorm() < (nodes[nearest].position - p).squaredNorm()) {
        nearest = static_cast<int>(i);
      }
    }
    return nearest;
  }

  config::NbvpStrategyParams params_;
  planning::PlanningParams planning_;
  std::mt19937_64 rng_;
  UnknownInView unknown_in_view_;
};

}  // namespace

std::unique_ptr<ExplorationStrategy> makeNbvpStrategy(const config::MissionConfig& config) {
  return std::make_unique<NbvpStrategy>(config.nbvp, config.planning, config.mission.seed);
}

}  // namespace mission
