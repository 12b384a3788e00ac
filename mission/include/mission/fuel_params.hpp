#pragma once
// The parameters of `nbv explore --planner fuel` (section `fuel` of the mission YAML).

namespace mission {

/// FUEL (Zhou et al., RA-L 2021; HKUST-Aerial-Robotics/FUEL): frontier clusters kept across
/// map updates, viewpoints on rings around each, an open ATSP over the clusters' best
/// viewpoints, a local refinement over the next few clusters' top viewpoints, and frequent
/// replanning. Defaults are FUEL's own, from its exploration_manager/launch/algorithm.xml
/// (`frontier/*`, `exploration/*`, `fsm/*`) and its C++ sources where named; the few that are
/// ours say so.
///
/// FUEL's lengths are those of its 4.5 m depth camera on a 0.1 m map. With
/// scale_with_sensor_range they are multiplied by (the active sensor's range fused into the
/// map) / reference_range_m, and cluster_min_area_m2 by that square: with the paper's camera
/// (bench/explore_fuel.yaml) they are FUEL's values exactly; with the default mission's 30 m
/// scanner the clusters, rings and horizons grow with the range the vehicle sees to. Counts
/// (cells seen, viewpoints, clusters refined) and times stay as they are.
struct FuelStrategyParams {
  // ---- frontier clusters (frontier/*)
  /// Clusters of this area or less are dropped: cluster_min 100 cells of FUEL's 0.1 m map, m^2
  /// (divided by the map's cell area).
  double cluster_min_area_m2 = 1.0;
  /// A cluster reaching farther than this from its centroid in x-y is split along its
  /// principal axis (cluster_size_xy), m.
  double cluster_size_xy_m = 2.0;
  /// Voxel of a cluster's down-sampled cells, which viewpoints are judged by (down_sample 3
  /// cells of 0.1 m), m.
  double downsample_voxel_m = 0.3;
  /// Frontier cells lower than this above the box's floor are ground noise (FUEL's
  /// expandFrontier drops cells below 0.4 m), m. Not scaled.
  double min_frontier_height_m = 0.4;

  // ---- viewpoints (frontier/candidate_*, min_visib_num)
  double candidate_rmin_m = 1.5;    ///< innermost ring around a cluster's centroid, m
  double candidate_rmax_m = 2.5;    ///< outermost ring, m
  int candidate_rnum = 3;           ///< ring spacing (rmax - rmin) / rnum: rnum + 1 rings
  double candidate_dphi_deg = 15.0; ///< spacing of the samples around a ring, deg
  /// A sample is a viewpoint when the sensor there sees more of the cluster's down-sampled
  /// cells than this (min_visib_num), cells.
  int min_visible_cells = 15;
  /// A cluster's top viewpoint is its best one at least this far from the vehicle
  /// (min_candidate_dist), m.
  double min_candidate_dist_m = 0.75;

  // ---- tour, refinement and cost (exploration/*)
  bool refine_local = true;       ///< refine the next clusters' viewpoints (refine_local)
  int refined_num = 7;            ///< at most this many clusters of the tour are refined (refined_num)
  /// Refinement stops after the first cluster whose top viewpoint lies farther than this from
  /// the vehicle, once two are in (refined_radius), m.
  double refined_radius_m = 5.0;
  int top_view_num = 15;          ///< viewpoints per refined cluster at most (top_view_num)
  /// A refined cluster's viewpoints see more than this share of its best one's cells (max_decay).
  double max_decay = 0.8;
  /// The motion-consistency weight: w_dir times the angle between the vehicle's motion and
  /// its first leg is added to that leg's travel time (w_dir), s/rad.
  double w_dir = 1.5;
  /// A leg whose straight line is blocked and for which no way was found is costed as this
  /// long (ViewNode::searchPath's fallback), m. Not scaled.
  double blocked_length_m = 1000.0;
  /// A leg whose straight line is blocked is costed by the shortest way through the known free
  /// space on a grid of this step (FUEL's A* in ViewNode::searchPath: 0.4 m), m.
  double cost_grid_step_m = 0.4;

  // ---- replanning (fsm/*, FastExplorationManager::planExploreMotion)
  /// A route is planned no further than this along its path: beyond it FUEL flies to an
  /// intermediate goal and replans (radius_far), m.
  double max_goal_distance_m = 5.0;
  /// Replan after this long on a route (thresh_replan3), s. Our vehicle stops at every
  /// waypoint: the loop ends the route at its next waypoint and plans from there.
  double replan_interval_s = 1.5;
  /// After this long on a route, replan once a cluster the map changed in has lost
  /// min_view_finish_fraction of its cells (thresh_replan2), s.
  double replan_min_time_s = 0.5;
  /// See replan_min_time_s (min_view_finish_fraction), (0, 1].
  double min_view_finish_fraction = 0.2;
  /// Ours: clusters of the tour tried in order when no path reaches the chosen viewpoint.
  int path_attempts = 3;

  // ---- sensor
  bool scale_with_sensor_range = true;  ///< see above
  /// The range FUEL's lengths are made for: its camera's (perception_utils/max_dist), m.
  double reference_range_m = 4.5;

  /// These parameters with every length multiplied by `factor` (areas by its square).
  FuelStrategyParams scaled(double factor) const {
    FuelStrategyParams p = *this;
    for (double* length : {&p.cluster_size_xy_m, &p.downsample_voxel_m, &p.candidate_rmin_m, &p.candidate_rmax_m,
                           &p.min_candidate_dist_m, &p.refined_radius_m, &p.max_goal_distance_m, &p.cost_grid_step_m})
      *length *= factor;
    p.cluster_min_area_m2 *= factor * factor;
    return p;
  }
};

}  // namespace mission
