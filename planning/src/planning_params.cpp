#include "planning/planning_params.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace planning {

namespace {

void require(bool ok, const std::string& field, const std::string& rule, double value) {
  if (!ok) {
    throw std::invalid_argument("planning parameter " + field + " must be " + rule + ", got " +
                                std::to_string(value));
  }
}

}  // namespace

double PlanningParams::motionResolution(double map_resolution) const {
  return motion_resolution_m > 0.0 ? motion_resolution_m : 0.5 * map_resolution;
}

void PlanningParams::validate(double map_resolution) const {
  if (planner != "RRTConnect" && planner != "InformedRRTstar" && planner != "BITstar") {
    throw std::invalid_argument("planning parameter planner must be RRTConnect, InformedRRTstar or "
                                "BITstar, got \"" + planner + "\"");
  }
  require(time_budget_s > 0.0 && std::isfinite(time_budget_s), "time_budget_s", "> 0 s", time_budget_s);
  require(motion_resolution_m >= 0.0 && motion_resolution_m <= 0.5 * map_resolution + 1e-12,
          "motion_resolution_m", "in [0, half the map resolution " +
          std::to_string(0.5 * map_resolution) + "] m", motion_resolution_m);
  require(range_m > 0.0 && std::isfinite(range_m), "range_m", "> 0 m", range_m);
  require(goal_search_radius_m >= 0.0 && std::isfinite(goal_search_radius_m),
          "goal_search_radius_m", ">= 0 m", goal_search_radius_m);
  require(gain_rate_drop_ratio >= 0.0 && std::isfinite(gain_rate_drop_ratio), "gain_rate_drop_ratio",
          ">= 0", gain_rate_drop_ratio);
  require(goal_alternatives >= 0, "goal_alternatives", ">= 0", goal_alternatives);
  require(limits.vmax > 0.0 && std::isfinite(limits.vmax), "limits.vmax", "> 0 m/s", limits.vmax);
  require(limits.amax > 0.0 && std::isfinite(limits.amax), "limits.amax", "> 0 m/s^2", limits.amax);
  require(limits.yaw_rate > 0.0 && std::isfinite(limits.yaw_rate), "limits.yaw_rate", "> 0 rad/s",
          limits.yaw_rate);
  require(exact_order_max >= 1 && exact_order_max <= 16, "exact_order_max", "in [1, 16]",
          exact_order_max);
  require(order_restarts >= 0, "order_restarts", ">= 0", order_restarts);
  require(screen_neighbours >= 0, "screen_neighbours", ">= 0", screen_neighbours);
  require(flown_nbvs >= 0, "flown_nbvs", ">= 0", flown_nbvs);
  require(threads >= 0, "threads", ">= 0", threads);
  for (int k = 0; k < 3; ++k) {
    const std::string axis(1, "xyz"[k]);
    require(std::isfinite(box_min[k]), "box_min." + axis, "finite", box_min[k]);
    require(box_max[k] > box_min[k] && std::isfinite(box_max[k]), "box_max." + axis,
            "finite and > box_min." + axis + " = " + std::to_string(box_min[k]), box_max[k]);
  }
}

}  // namespace planning
