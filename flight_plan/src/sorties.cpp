#include "flight_plan/sorties.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "file_formats/number_text.hpp"
#include "parallel/parallel_for.hpp"
#include "planning/path_planner.hpp"
#include "planning/trajectory.hpp"

namespace flight_plan {

namespace {

constexpr double kUnreachable = std::numeric_limits<double>::infinity();

std::string seconds(double s) { return file_formats::formatNumber(std::round(s * 10.0) / 10.0) + " s"; }

/// The tour's NBVs in flying order: where each is seen from, its heading and rank, and the
/// path from the one before (the first's from the tour's start).
struct TourStops {
  std::vector<Eigen::Vector3d> position;
  std::vector<double> yaw;
  std::vector<int> rank;
  std::vector<planning::Path> from_previous;
};

TourStops stopsOf(const planning::Route& route) {
  TourStops t;
  planning::Path leg{route.waypoints.front().position};
  for (std::size_t i = 1; i < route.waypoints.size(); ++i) {
    const planning::Waypoint& w = route.waypoints[i];
    if (w.position != leg.back()) leg.push_back(w.position);
    if (!w.nbv_rank) continue;
    t.position.push_back(w.position);
    t.yaw.push_back(w.yaw);
    t.rank.push_back(*w.nbv_rank);
    t.from_previous.push_back(leg);
    leg = {w.position};
  }
  return t;
}

/// Legs are timed as the sortie routes are built: appendLeg, then the view turn at an NBV.
class LegTimer {
 public:
  LegTimer(const planning::FlightLimits& limits, double turn) : limits_(limits), turn_(turn) {}

  /// Appends the leg along `path` to `route`, ending at `yaw` (and its NBV's turn, with a rank).
  void append(planning::Route& route, const planning::Path& path, double yaw, std::optional<int> rank) const {
    planning::appendLeg(route, path, yaw, rank, limits_);
    if (rank && std::abs(turn_) > 0.0) planning::appendTurnInPlace(route, turn_, limits_);
  }
  /// The time of that leg flown from rest facing `yaw_from`; +inf without a path.
  double time(const std::optional<planning::Path>& path, double yaw_from, double yaw, std::optional<int> rank) const {
    if (!path) return kUnreachable;
    planning::Route r = planning::startRoute(path->front(), yaw_from);
    append(r, *path, yaw, rank);
    return r.flight_time_s;
  }
  /// The heading after an NBV's turn.
  double yawAfter(const Eigen::Vector3d& at, double yaw) const {
    planning::Route r = planning::startRoute(at, yaw);
    append(r, {at}, yaw, 0);
    return r.waypoints.back().yaw;
  }

 private:
  planning::FlightLimits limits_;
  double turn_;
};

/// Paths from `start` to every stop, planned side by side (the way back is each reversed: the
/// map and the vehicle are the same both ways).
std::vector<std::optional<planning::Path>> pathsOut(const planning::PathPlanner& planner, const TourStops& stops,
                                                    const Eigen::Vector3d& start, int threads) {
  std::vector<std::optional<planning::Path>> paths(stops.position.size());
  parallel::parallelFor(paths.size(), threads, [&](std::size_t i) { paths[i] = planner.plan(start, stops.position[i]); });
  return paths;
}

std::optional<planning::Path> reversed(std::optional<planning::Path> path) {
  if (path) std::reverse(path->begin(), path->end());
  return path;
}

}  // namespace

double sortieTime(const TourCosts& c, TourRange range) {
  const auto [first, last] = range;
  double t = c.out[first] + c.back[last - 1];
  for (std::size_t k = first; k < last; ++k) t += c.hold[k] + (k + 1 < last ? c.between[k] : 0.0);
  return t;
}

std::optional<std::vector<TourRange>> splitTour(const TourCosts& costs, const SplitLimits& limits) {
  const std::size_t n = costs.size();
  if (n == 0) return std::vector<TourRange>{};
  const std::size_t most = std::min<std::size_t>(n, std::size_t(std::max(1, limits.max_sorties)));
  // best[s][j]: the least time that flies the tour's first j NBVs in s sorties; from[s][j]
  // where the last of them begins.
  std::vector<std::vector<double>> best(most + 1, std::vector<double>(n + 1, kUnreachable));
  std::vector<std::vector<std::size_t>> from(most + 1, std::vector<std::size_t>(n + 1, 0));
  best[0][0] = 0.0;
  for (std::size_t s = 1; s <= most; ++s) {
    for (std::size_t i = 0; i < n; ++i) {
      if (best[s - 1][i] == kUnreachable) continue;
      // Sorties over [i, j), j growing: the route's inner part grows by a leg and a hold.
      double inner = 0.0;
      for (std::size_t j = i + 1; j <= n; ++j) {
        inner += costs.hold[j - 1] + (j - 1 > i ? costs.between[j - 2] : 0.0);
        const double t = costs.out[i] + inner + costs.back[j - 1];
        if (inner > limits.budget_s) break;  // longer sorties over [i, ..) only add to it
        if (t > limits.budget_s) continue;
        const double total = best[s - 1][i] + t + (s > 1 ? limits.swap_s : 0.0);
        if (total < best[s][j]) best[s][j] = total, from[s][j] = i;
      }
    }
  }
  std::size_t sorties = 0;
  for (std::size_t s = 1; s <= most; ++s)
    if (best[s][n] < (sorties ? best[sorties][n] : kUnreachable)) sorties = s;
  if (sorties == 0) return std::nullopt;
  std::vector<TourRange> split(sorties);
  for (std::size_t s = sorties, j = n; s > 0; j = from[s][j], --s) split[s - 1] = {from[s][j], j};
  return split;
}

std::vector<SortieRoute> planSorties(const mapping::CollisionModel& model, const Eigen::Vector3d& start,
                                     const std::vector<nbv::Viewpoint>& nbvs, const config::MissionConfig& config,
                                     const SplitLimits& limits, std::vector<planning::DroppedNbv>& dropped) {
  const planning::PathPlanner planner(model, config.planning);
  const LegTimer legs(config.planning.limits, config.particle.view_sweep_deg * M_PI / 180.0);
  const int threads = config.planning.threads;
  std::vector<nbv::Viewpoint> views = nbvs;
  for (;;) {
    planning::RoutePlan tour = planning::planRoute(model, start, 0.0, views, config.planning);
    if (tour.order.empty()) {
      std::string reasons;
      for (const planning::DroppedNbv& d : tour.dropped) reasons += "; NBV " + std::to_string(d.rank) + ": " + d.reason;
      throw std::runtime_error("no NBV can be reached from the start" + reasons);
    }
    const TourStops stops = stopsOf(tour.route);
    const std::size_t n = stops.rank.size();
    const auto out = pathsOut(planner, stops, start, threads);
    TourCosts costs;
    std::vector<double> yaw_after(n);
    for (std::size_t i = 0; i < n; ++i) {
      yaw_after[i] = legs.yawAfter(stops.position[i], stops.yaw[i]);
      costs.out.push_back(legs.time(out[i], 0.0, stops.yaw[i], stops.rank[i]));
      costs.back.push_back(legs.time(reversed(out[i]), yaw_after[i], 0.0, std::nullopt));
      costs.hold.push_back(config.flight_export.nbv_hold_s);
      if (i + 1 < n) costs.between.push_back(legs.time(stops.from_previous[i + 1], yaw_after[i], stops.yaw[i + 1], stops.rank[i + 1]));
    }
    if (const auto split = splitTour(costs, limits)) {
      dropped.insert(dropped.end(), tour.dropped.begin(), tour.dropped.end());
      std::vector<SortieRoute> sorties;
      for (std::size_t s = 0; s < split->size(); ++s) {
        const auto [first, last] = (*split)[s];
        SortieRoute r;
        r.plan.route = planning::startRoute(start, 0.0);
        legs.append(r.plan.route, *out[first], stops.yaw[first], stops.rank[first]);
        for (std::size_t k = first + 1; k < last; ++k) legs.append(r.plan.route, stops.from_previous[k], stops.yaw[k], stops.rank[k]);
        legs.append(r.plan.route, *reversed(out[last - 1]), 0.0, std::nullopt);
        r.plan.order.assign(stops.rank.begin() + std::ptrdiff_t(first), stops.rank.begin() + std::ptrdiff_t(last));
        r.plan.ordered = int(r.plan.order.size());
        r.route_time_s = sortieTime(costs, (*split)[s]);
        sorties.push_back(std::move(r));
      }
      spdlog::info("plan: {} NBVs in {} sorties of {}", n, sorties.size(), [&] {
        std::string t;
        for (const SortieRoute& r : sorties) t += (t.empty() ? "" : ", ") + seconds(r.route_time_s);
        return t;
      }());
      return sorties;
    }
    // No split fits: an NBV that fits no sortie alone goes, else the least valuable.
    std::size_t worst = n;
    for (std::size_t i = 0; i < n && worst == n; ++i) {
      if (sortieTime(costs, {i, i + 1}) > limits.budget_s) worst = i;
    }
    std::string reason;
    if (worst < n && !out[worst]) {
      reason = "unreachable: no path between the start and it";
    } else if (worst < n) {
      reason = "over budget: alone it takes " + seconds(sortieTime(costs, {worst, worst + 1})) + " of the " +
               seconds(limits.budget_s) + " a battery allows";
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        const auto gain = [&](std::size_t k) {
          return std::find_if(views.begin(), views.end(), [&](const nbv::Viewpoint& v) { return v.rank == stops.rank[k]; })->gain;
        };
        if (worst == n || gain(i) < gain(worst)) worst = i;
      }
      reason = "over budget: the " + std::to_string(n) + " NBVs need more than mission.batteries " +
               std::to_string(limits.max_sorties) + " sorties; this one gains least";
    }
    if (n == 1) {
      throw std::invalid_argument("mission.flight_time_budget_s " + file_formats::formatNumber(config.mission.flight_time_budget_s) +
                                  " s is too short to reach any NBV: the last one left, NBV " +
                                  std::to_string(stops.rank[worst]) + ", is " + reason);
    }
    dropped.push_back({stops.rank[worst], reason, false});
    spdlog::info("plan: dropping NBV {} ({})", stops.rank[worst], reason);
    views.erase(std::remove_if(views.begin(), views.end(), [&](const nbv::Viewpoint& v) { return v.rank == stops.rank[worst]; }),
                views.end());
  }
}

}  // namespace flight_plan
