#pragma once
#include <atomic>
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "mapping/collision_model.hpp"
#include "planning/planning_params.hpp"

namespace planning {

/// A collision-free polyline, start first.
using Path = std::vector<Eigen::Vector3d>;

double pathLength(const Path& path);

/// Point-to-point paths in the planning box with OMPL (RealVectorStateSpace(3)); a state is
/// valid when the CollisionModel says the vehicle is free there, a motion when its straight
/// segment is (checked at the motion resolution). Thread-safe: each query builds its own OMPL
/// problem, so several may run at once on one planner.
class PathPlanner {
 public:
  /// Keeps a reference to `model`. Throws std::invalid_argument on bad parameters.
  PathPlanner(const mapping::CollisionModel& model, PlanningParams params);

  /// A path from start to goal, or nullopt when none was found within the time budget.
  /// A direct segment is tried first. Throws std::invalid_argument if start or goal is outside
  /// the box or in collision. `seed` seeds this query's samplers (default: params().seed).
  std::optional<Path> plan(const Eigen::Vector3d& start, const Eigen::Vector3d& goal) const;
  std::optional<Path> plan(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                           std::uint32_t seed) const;
  /// The same, given up (nullopt) as soon as `*cancel` turns true: for searches run side by
  /// side of which only the first to succeed in some order is wanted.
  std::optional<Path> plan(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, std::uint32_t seed,
                           const std::atomic<bool>& cancel) const;

  bool inBox(const Eigen::Vector3d& p) const;
  /// In the box and free.
  bool isValid(const Eigen::Vector3d& p) const;
  /// The straight motion a→b is free (both ends in the box: the box is convex).
  bool isMotionValid(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  double motionResolution() const { return resolution_; }
  const mapping::CollisionModel& model() const { return model_; }
  const PlanningParams& params() const { return params_; }

 private:
  /// Throws std::invalid_argument naming `what` if p is outside the box or in collision.
  void requireValid(const Eigen::Vector3d& p, const char* what) const;

  const mapping::CollisionModel& model_;
  PlanningParams params_;
  double resolution_;
};

}  // namespace planning
