#pragma once
// Missions longer than one battery (issue 34): the tour over the NBVs worth flying, cut into
// sorties that each fit the battery, each from the start above home (or above the landing site
// of `nbv plan --landing`) and back to it.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "config/mission_config.hpp"
#include "mapping/collision_model.hpp"
#include "nbv/viewpoint.hpp"
#include "planning/route_planner.hpp"

namespace flight_plan {

/// What a split of a tour weighs, s. NBV i is the tour's i-th (0-based): `out[i]` is the leg
/// from the start to it, `back[i]` from it to the start, `between[i]` from NBV i to NBV i+1
/// along the tour; each leg with the view turn at the NBV it ends at, `hold[i]` the hover there.
struct TourCosts {
  std::vector<double> out, back, between, hold;
  std::size_t size() const { return hold.size(); }
};

/// A sortie's NBVs: the tour's [first, last).
using TourRange = std::pair<std::size_t, std::size_t>;

/// The time of a sortie over the tour's NBVs [first, last): out, between, holds, back.
double sortieTime(const TourCosts& costs, TourRange range);

/// The battery a sortie may spend on its route, s (mission.flight_time_budget_s less reserve,
/// take-off and landing), how many sorties there may be (mission.batteries), and the swap
/// between two (mission.battery_swap_s).
struct SplitLimits {
  double budget_s = 0.0;
  int max_sorties = 1;
  double swap_s = 0.0;
};

/// The split of the tour, in its order, into consecutive sorties that takes least time in all
/// (flights and the swaps between them) with each sortie within its budget and at most
/// max_sorties of them: Beasley's route-first, cluster-second split, exact for the order (a
/// shortest path over the tour's cut points). Nothing when no split fits: an NBV that alone
/// is over budget, or more sorties needed than there are.
std::optional<std::vector<TourRange>> splitTour(const TourCosts& costs, const SplitLimits& limits);

/// One sortie of a plan: its route from the start and back, timed, with the view turn at each
/// NBV (as the single-battery route has), and its NBV ranks in flying order.
struct SortieRoute {
  planning::RoutePlan plan;
  double route_time_s = 0.0;  ///< route with holds, s (what the budget bounds)
};

/// The NBVs worth flying as sorties: the tour over all of them from `start` (the order that
/// takes least flight time, planning::planRoute), the legs between the start and each NBV
/// planned both ways, then split (splitTour). Where no split fits, an NBV that fits no battery
/// alone, else the least valuable, is left out (`dropped` says why) and the tour planned again.
/// Throws std::runtime_error when no NBV can be reached, std::invalid_argument when none fits
/// a battery.
std::vector<SortieRoute> planSorties(const mapping::CollisionModel& model, const Eigen::Vector3d& start,
                                     const std::vector<nbv::Viewpoint>& nbvs, const config::MissionConfig& config,
                                     const SplitLimits& limits, std::vector<planning::DroppedNbv>& dropped);

}  // namespace flight_plan
