#include "mission/return_home.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <optional>
#include <vector>

#include "planning/path_planner.hpp"
#include "planning/trajectory.hpp"

namespace mission {

namespace {

/// How far a retraced path may deviate from the flown poses, m (well inside the safety margin).
constexpr double kRetraceTolerance = 0.02;

/// The polyline through `points` with a vertex only where it turns: each straight run keeps
/// every point within `tolerance` of its chord (so the vehicle does not stop every few cm).
planning::Path straightRuns(const planning::Path& points, double tolerance) {
  if (points.size() < 3) return points;
  planning::Path out{points.front()};
  std::size_t anchor = 0;
  auto chordHolds = [&](std::size_t end) {
    const Eigen::Vector3d a = points[anchor], d = points[end] - a;
    const double len2 = d.squaredNorm();
    for (std::size_t k = anchor + 1; k < end; ++k) {
      const double u = len2 > 0 ? std::clamp((points[k] - a).dot(d) / len2, 0.0, 1.0) : 0.0;
      if ((points[k] - (a + u * d)).norm() > tolerance) return false;
    }
    return true;
  };
  for (std::size_t i = 2; i < points.size(); ++i) {
    if (!chordHolds(i)) {
      anchor = i - 1;
      out.push_back(points[anchor]);
    }
  }
  out.push_back(points.back());
  return out;
}

/// Flies to `above_home` on planned paths, re-validated on the way and replanned when
/// blocked. False when no attempt got there (no path, or each one blocked).
bool flyPlannedHome(Flight& flight, const config::MissionConfig& config,
                    const Eigen::Vector3d& above_home) {
  const auto arrived = [&] { return (flight.pose().position - above_home).norm() < 0.1; };
  planning::PlanningParams params = config.planning;
  for (int attempt = 0; attempt < 3; ++attempt, params.time_budget_s *= 4) {
    if (arrived()) return true;
    std::optional<planning::Path> path;
    try {
      path = planning::PathPlanner(flight.collision(), params)
                 .plan(flight.pose().position, above_home);
    } catch (const std::invalid_argument& e) {
      spdlog::warn("[{:7.1f} s] no path home: {}", flight.t(), e.what());
      return false;
    }
    if (!path) continue;
    planning::Route route = planning::startRoute(flight.pose().position, flight.pose().yaw);
    planning::appendLeg(route, *path, flight.pose().yaw, std::nullopt, config.planning.limits);
    if (flight.fly(route, "return home")) return true;
  }
  return arrived();
}

/// The positions of poses [begin, end), latest first: the way back over that part of the flight.
std::vector<Eigen::Vector3d> wayBack(const std::vector<sim_world::Pose>& poses, std::size_t begin,
                                     std::size_t end) {
  std::vector<Eigen::Vector3d> out;
  for (std::size_t i = end; i-- > begin;) out.push_back(poses[i].position);
  return out;
}

/// Flies along `way_back` (flown positions, latest first), every one of which the vehicle has
/// already flown without collision, so it is not re-validated. With `until_path_home`, it
/// stops at the first position (every retrace_step_m) from which a path home is found.
/// Returns how many positions of `way_back` it used.
std::size_t retrace(Flight& flight, const config::MissionConfig& config,
                    const Eigen::Vector3d& above_home, const std::vector<Eigen::Vector3d>& way_back,
                    bool until_path_home) {
  spdlog::warn("[{:7.1f} s] retracing the flown trajectory {}", flight.t(),
               until_path_home ? "until a path home starts" : "all the way home");
  const planning::PathPlanner planner(flight.collision(), config.planning);
  const bool home_valid = planner.isValid(above_home);
  planning::Path flown{flight.pose().position};
  double since_try = 0.0;
  std::size_t used = 0;
  while (used < way_back.size()) {
    since_try += (way_back[used] - flown.back()).norm();
    flown.push_back(way_back[used++]);
    if (!until_path_home || since_try < config.loop.retrace_step_m) continue;
    since_try = 0.0;
    if (home_valid && planner.isValid(flown.back()) && planner.plan(flown.back(), above_home))
      break;
  }
  planning::Route route = planning::startRoute(flight.pose().position, flight.pose().yaw);
  planning::appendLeg(route, straightRuns(flown, kRetraceTolerance), flight.pose().yaw,
                      std::nullopt, config.planning.limits);
  flight.fly(route, "return home", /*revalidate=*/false);
  return used;
}

}  // namespace

void returnHome(Flight& flight, const config::MissionConfig& config,
                const Eigen::Vector3d& above_home, const std::vector<sim_world::Pose>& poses,
                std::size_t sortie_begin) {
  if (flyPlannedHome(flight, config, above_home)) return;
  const std::vector<Eigen::Vector3d> way_back = wayBack(poses, sortie_begin, poses.size());
  const std::size_t used = retrace(flight, config, above_home, way_back, /*until_path_home=*/true);
  const std::size_t retraced = poses.size();
  if (flyPlannedHome(flight, config, above_home)) return;
  std::vector<Eigen::Vector3d> rest = wayBack(poses, retraced, poses.size());
  rest.insert(rest.end(), way_back.begin() + static_cast<std::ptrdiff_t>(used), way_back.end());
  retrace(flight, config, above_home, rest, /*until_path_home=*/false);
}

}  // namespace mission
