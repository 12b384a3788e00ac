// Section `fuel` of the mission YAML (FuelStrategyParams, mission/fuel_params.hpp).
#include <stdexcept>
#include <string>

#include "mission/mission_config.hpp"
#include "number_text.hpp"

namespace mission {

void bindConfig(ConfigSection& s, FuelStrategyParams& p) {
  s.add("cluster_min_area_m2", p.cluster_min_area_m2,
        "frontier clusters of this area or less are dropped (FUEL: cluster_min 100 cells of 0.1 m)", "m^2",
        Range::nonNegative())
      .add("cluster_size_xy_m", p.cluster_size_xy_m,
           "a cluster reaching farther from its centroid in x-y is split along its principal axis (cluster_size_xy)", "m",
           Range::positive())
      .add("downsample_voxel_m", p.downsample_voxel_m,
           "voxel of the down-sampled cells viewpoints are judged by (down_sample 3 x 0.1 m)", "m", Range::positive())
      .add("min_frontier_height_m", p.min_frontier_height_m,
           "frontier cells lower above the box floor are ground noise (FUEL: 0.4 m); not scaled", "m",
           Range::nonNegative())
      .add("candidate_rmin_m", p.candidate_rmin_m, "innermost ring of viewpoint samples (candidate_rmin)", "m",
           Range::nonNegative())
      .add("candidate_rmax_m", p.candidate_rmax_m, "outermost ring (candidate_rmax)", "m", Range::nonNegative())
      .add("candidate_rnum", p.candidate_rnum, "ring spacing (rmax - rmin) / rnum (candidate_rnum)", "",
           Range::atLeast(1))
      .add("candidate_dphi_deg", p.candidate_dphi_deg, "sample spacing around a ring (candidate_dphi)", "deg",
           Range::aboveUpTo(0.0, 360.0))
      .add("min_visible_cells", p.min_visible_cells,
           "a sample is a viewpoint when it sees more of the cluster's down-sampled cells (min_visib_num)", "cells",
           Range::atLeast(0))
      .add("min_candidate_dist_m", p.min_candidate_dist_m,
           "a cluster's top viewpoint is its best one at least this far from the vehicle (min_candidate_dist)", "m",
           Range::nonNegative())
      .add("refine_local", p.refine_local, "refine the viewpoints of the tour's next clusters (refine_local)")
      .add("refined_num", p.refined_num, "clusters of the tour refined at most (refined_num)", "", Range::atLeast(1))
      .add("refined_radius_m", p.refined_radius_m,
           "refinement stops after the first cluster farther than this, once two are in (refined_radius)", "m",
           Range::nonNegative())
      .add("top_view_num", p.top_view_num, "viewpoints per refined cluster at most (top_view_num)", "",
           Range::atLeast(1))
      .add("max_decay", p.max_decay,
           "a refined cluster's viewpoints see more than this share of its best one's cells (max_decay)", "",
           Range::between(0.0, 1.0))
      .add("w_dir", p.w_dir,
           "motion consistency: this times the angle between the vehicle's motion and its first leg is added to "
           "the leg's travel time (w_dir)", "s/rad", Range::nonNegative())
      .add("blocked_length_m", p.blocked_length_m,
           "a blocked leg without a way found is costed as this long (FUEL's searchPath fallback); not scaled", "m",
           Range::positive())
      .add("cost_grid_step_m", p.cost_grid_step_m,
           "a blocked leg is costed by the shortest way through known free space on a grid of this step (FUEL's A*: "
           "0.4 m)", "m", Range::positive())
      .add("max_goal_distance_m", p.max_goal_distance_m,
           "a route goes no further along its path; FUEL then replans (radius_far)", "m", Range::positive())
      .add("replan_interval_s", p.replan_interval_s,
           "replan after this long on a route, at its next waypoint (thresh_replan3)", "s", Range::positive())
      .add("replan_min_time_s", p.replan_min_time_s,
           "after this long on a route, replan once a cluster the map changed in lost min_view_finish_fraction of "
           "its cells (thresh_replan2)", "s", Range::nonNegative())
      .add("min_view_finish_fraction", p.min_view_finish_fraction, "see replan_min_time_s (min_view_finish_fraction)",
           "", Range::aboveUpTo(0.0, 1.0))
      .add("path_attempts", p.path_attempts,
           "clusters of the tour tried in order when no path reaches the chosen viewpoint", "", Range::atLeast(1))
      .add("scale_with_sensor_range", p.scale_with_sensor_range,
           "multiply the lengths above (cluster size, voxel, rings, distances, radius, grid step, goal distance) by the active "
           "sensor's fused range / reference_range_m, the minimum area by its square")
      .add("reference_range_m", p.reference_range_m,
           "the sensor range FUEL's lengths are made for (perception_utils/max_dist)", "m", Range::positive())
      .check([&p] {
        if (!(p.candidate_rmax_m >= p.candidate_rmin_m)) {
          throw std::invalid_argument("candidate_rmax_m (" + detail::formatNumber(p.candidate_rmax_m) +
                                      ") must be at least candidate_rmin_m (" +
                                      detail::formatNumber(p.candidate_rmin_m) + ")");
        }
      });
}

}  // namespace mission
